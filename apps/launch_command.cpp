// meshlm launch: N local processes of one meshlm command with the variables
// torchrun sets, for data-parallel training on one machine or, with
// --nnodes / --node-rank, one of several machines.
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "core/child_process.hpp"
#include "core/error.hpp"

namespace meshlm::cli {
namespace {

struct LaunchOptions {
  int nproc = 2, nnodes = 1, node_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::vector<std::string> command;
};

std::vector<pid_t> g_children;
void forward_signal(int sig) {
  for (pid_t p : g_children) kill(p, sig);
}

int run_launch(const LaunchOptions& o) {
  MESHLM_CHECK(o.nproc >= 1 && o.nnodes >= 1 && o.node_rank >= 0 && o.node_rank < o.nnodes,
               "launch: need --nproc >= 1, --nnodes >= 1 and 0 <= --node-rank < --nnodes");
  MESHLM_CHECK(!o.command.empty(), "launch: no command after --, e.g. meshlm launch --nproc 2 -- train --config ...");
  const std::string self = current_executable();
  const int world = o.nproc * o.nnodes;
  std::vector<ChildProcess> children;
  for (int local = 0; local < o.nproc; ++local) {
    std::vector<std::string> args{self};
    args.insert(args.end(), o.command.begin(), o.command.end());
    const int rank = o.node_rank * o.nproc + local;
    children.push_back(spawn_child(args, "", {"RANK=" + std::to_string(rank), "WORLD_SIZE=" + std::to_string(world),
                                              "LOCAL_RANK=" + std::to_string(local), "LOCAL_WORLD_SIZE=" + std::to_string(o.nproc),
                                              "MASTER_ADDR=" + o.master_addr, "MASTER_PORT=" + std::to_string(o.master_port)}));
    g_children.push_back(children.back().pid);
  }
  signal(SIGTERM, forward_signal);  // Ctrl-C reaches the children through the terminal already
  int status = 0;
  while (!children.empty()) {
    const ChildExit e = wait_any(&children);
    if (e.exit_code != 0 && status == 0) {
      status = e.exit_code;
      std::fprintf(stderr, "meshlm launch: a process exited with status %d; stopping the others\n", e.exit_code);
      for (const auto& c : children) kill(c.pid, SIGTERM);
    }
  }
  return status;
}

}  // namespace

std::function<int()> add_launch_command(CLI::App& app) {
  auto o = std::make_shared<LaunchOptions>();
  CLI::App* sub = app.add_subcommand("launch", "Run a meshlm command in N data-parallel processes (torchrun's variables)");
  sub->add_option("--nproc", o->nproc, "processes on this machine")->capture_default_str();
  sub->add_option("--nnodes", o->nnodes, "machines taking part")->capture_default_str();
  sub->add_option("--node-rank", o->node_rank, "this machine's index (0 hosts the store)")->capture_default_str();
  sub->add_option("--master-addr", o->master_addr, "address of machine 0")->capture_default_str();
  sub->add_option("--master-port", o->master_port, "port of the store on machine 0")->capture_default_str();
  sub->add_option("command", o->command, "the meshlm command and its arguments, after --")->required();
  sub->prefix_command();
  return [o] { return run_launch(*o); };
}

}  // namespace meshlm::cli
