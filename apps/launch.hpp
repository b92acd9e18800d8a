// Local data-parallel processes of one meshlm command (meshlm launch, and a
// training with train.local_ranks > 1, which launches itself).
#pragma once

#include <string>
#include <vector>

namespace meshlm::cli {

struct LaunchOptions {
  int nproc = 2, nnodes = 1, node_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  double grace_s = 30;
  std::vector<std::string> command;  // the meshlm subcommand and its arguments
};

// Runs the command in nproc processes of this executable with torchrun's
// variables; once one fails, SIGTERM to the others and SIGKILL after grace_s.
// Returns the first failing status (0 when all succeed).
int run_launch(const LaunchOptions& options);

// A TCP port on 127.0.0.1 that nothing listens on now (the kernel's pick).
int free_local_port();

}  // namespace meshlm::cli
