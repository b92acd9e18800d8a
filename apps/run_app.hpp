// What both command-line binaries share: the LibTorch-free subcommands and
// the one place where errors from any layer are caught, printed and turned
// into a non-zero exit status.
#pragma once

#include <functional>
#include <vector>

#include "apps/commands.hpp"

namespace meshlm::cli {

using CommandAdder = std::function<std::function<int()>(CLI::App&)>;

// tokenize, detokenize, prepare, merge-datasets, compare, launch, corpus-manifest.
std::vector<CommandAdder> torch_free_commands();

// Registers `adders` on `app`, parses, runs the chosen command.
int run_app(CLI::App& app, const std::vector<CommandAdder>& adders, int argc, char** argv);

}  // namespace meshlm::cli
