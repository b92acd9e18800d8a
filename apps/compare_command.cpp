// meshlm compare: evaluation folders side by side (e.g. seen and unseen shapes).
#include <cstdio>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "eval/summary_compare.hpp"

namespace meshlm::cli {

std::function<int()> add_compare_command(CLI::App& app) {
  auto folders = std::make_shared<std::vector<std::string>>();
  auto names = std::make_shared<std::vector<std::string>>();
  CLI::App* sub = app.add_subcommand("compare", "Print the summaries of eval folders side by side");
  sub->add_option("folders", *folders, "eval output folders (each holds summary.json)")->required();
  // One value per --name, so that the folders after it stay positional.
  sub->add_option("--name", *names, "a label per folder, in order (default: the folder)")->allow_extra_args(false);
  return [folders, names] {
    MESHLM_CHECK(names->empty() || names->size() == folders->size(),
                 "compare: " << names->size() << " --name for " << folders->size() << " folders");
    std::vector<NamedEval> evals;
    for (std::size_t i = 0; i < folders->size(); ++i) evals.push_back({names->empty() ? (*folders)[i] : (*names)[i], (*folders)[i]});
    std::fputs(compare_evaluations(evals).c_str(), stdout);
    return 0;
  };
}

}  // namespace meshlm::cli
