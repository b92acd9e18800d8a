#include "apps/run_app.hpp"

#include <iostream>
#include <map>

#include "apps/renamed_flags.hpp"
#include "core/error.hpp"
#include "core/heap_policy.hpp"

namespace meshlm::cli {

std::vector<CommandAdder> torch_free_commands() {
  return {add_tokenize_command,  add_detokenize_command,     add_prepare_command,         add_merge_datasets_command,
          add_select_records_command, add_compare_command, add_launch_command, add_corpus_manifest_command,
          add_formats_command, add_neighbours_command};
}

int run_app(CLI::App& app, const std::vector<CommandAdder>& adders, int argc, char** argv) {
  keep_freed_memory_in_heap();
  std::map<CLI::App*, std::function<int()>> actions;
  for (const auto& adder : adders) {
    const std::size_t before = app.get_subcommands({}).size();
    auto action = adder(app);
    actions[app.get_subcommands({})[before]] = action;
  }
  warn_renamed_flags(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const meshlm::Error& e) {
    std::cerr << "meshlm: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "meshlm: unexpected error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}

}  // namespace meshlm::cli
