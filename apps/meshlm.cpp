// meshlm: the command-line entry point. Commands that need no model run
// here, without LibTorch; the others (apps/torch_commands.hpp) are handed to
// meshlm-torch in the same folder with their arguments unchanged.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

#include "apps/run_app.hpp"
#include "apps/torch_commands.hpp"

namespace {

int exec_torch_part(char** argv) {
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  const std::string torch_part = (self.parent_path() / "meshlm-torch").string();
  argv[0] = const_cast<char*>(torch_part.c_str());
  execv(torch_part.c_str(), argv);
  std::cerr << "meshlm: error: " << argv[1] << " needs " << torch_part << " (the LibTorch part of meshlm): "
            << std::strerror(errno) << "\n";
  return 127;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1)
    for (const auto& c : meshlm::cli::kTorchCommands)
      if (std::strcmp(argv[1], c.name) == 0) return exec_torch_part(argv);
  CLI::App app{"meshlm: autoregressive artist-mesh generation (MeshAnything V2 reproduction)"};
  app.require_subcommand(1);
  // Listed in the help; never parsed here (handed over above).
  for (const auto& c : meshlm::cli::kTorchCommands) app.add_subcommand(c.name, c.description);
  return meshlm::cli::run_app(app, meshlm::cli::torch_free_commands(), argc, argv);
}
