// meshlm formats: the mesh file extensions meshlm reads, one per line, with
// the library that reads each (scripts/corpus.sh gathers files by this list).
#include <cstdio>

#include "apps/commands.hpp"
#include "data/io/mesh_io.hpp"

namespace meshlm::cli {

std::function<int()> add_formats_command(CLI::App& app) {
  auto names_only = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("formats", "List the mesh file extensions meshlm reads");
  sub->add_flag("--extensions", *names_only, "extensions only, without the dot (for scripts)");
  return [names_only] {
    for (const auto& f : mesh_formats()) {
      if (*names_only) {
        std::printf("%s\n", f.extension.c_str() + 1);
      } else {
        std::printf("%-10s %s\n", f.extension.c_str(), f.reader.c_str());
      }
    }
    return 0;
  };
}

}  // namespace meshlm::cli
