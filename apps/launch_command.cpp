// meshlm launch: N local processes of one meshlm command with the variables
// torchrun sets, for data-parallel training on one machine or, with
// --nnodes / --node-rank, one of several machines.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/launch.hpp"
#include "core/child_process.hpp"
#include "core/error.hpp"

namespace meshlm::cli {
namespace {

std::vector<pid_t> g_children;
void forward_signal(int sig) {
  for (pid_t p : g_children) kill(p, sig);
}

}  // namespace

int run_launch(const LaunchOptions& o) {
  MESHLM_CHECK(o.nproc >= 1 && o.nnodes >= 1 && o.node_rank >= 0 && o.node_rank < o.nnodes,
               "launch: need --nproc >= 1, --nnodes >= 1 and 0 <= --node-rank < --nnodes");
  MESHLM_CHECK(o.grace_s >= 0, "launch: --grace-s must not be negative, got " << o.grace_s);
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
  auto rank_of = [&](pid_t pid) {
    for (std::size_t i = 0; i < g_children.size(); ++i)
      if (g_children[i] == pid) return o.node_rank * o.nproc + static_cast<int>(i);
    return -1;
  };
  int status = 0;
  bool killed = false;
  std::chrono::steady_clock::time_point kill_at;
  while (!children.empty()) {
    // After a failure the others get SIGTERM, and SIGKILL once the grace is
    // over: a stopped (SIGSTOP) or hung rank ignores SIGTERM and would keep
    // launch waiting forever.
    std::optional<ChildExit> e;
    if (status == 0 || killed) {
      e = wait_any(&children);
    } else {
      const double left = std::chrono::duration<double>(kill_at - std::chrono::steady_clock::now()).count();
      e = wait_any_for(&children, std::max(0.0, left));
      if (!e) {
        for (const auto& c : children) {
          std::fprintf(stderr, "meshlm launch: rank %d (pid %d) did not stop within %g s of SIGTERM; killing it\n",
                       rank_of(c.pid), static_cast<int>(c.pid), o.grace_s);
          kill(c.pid, SIGKILL);
        }
        killed = true;
        continue;
      }
    }
    if (e->exit_code != 0 && status == 0) {
      status = e->exit_code;
      std::fprintf(stderr, "meshlm launch: rank %d exited with status %d; stopping the others\n", rank_of(e->pid),
                   e->exit_code);
      for (const auto& c : children) kill(c.pid, SIGTERM);
      kill_at = std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o.grace_s));
    }
  }
  return status;
}

int free_local_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  MESHLM_CHECK(fd >= 0, "launch: cannot open a socket to find a free port: " << std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  const int err = errno;
  close(fd);
  MESHLM_CHECK(ok, "launch: no free port on 127.0.0.1: " << std::strerror(err));
  return ntohs(a.sin_port);
}

std::function<int()> add_launch_command(CLI::App& app) {
  auto o = std::make_shared<LaunchOptions>();
  CLI::App* sub = app.add_subcommand("launch", "Run a meshlm command in N data-parallel processes (torchrun's variables)");
  sub->add_option("--nproc", o->nproc, "processes on this machine")->capture_default_str();
  sub->add_option("--nnodes", o->nnodes, "machines taking part")->capture_default_str();
  sub->add_option("--node-rank", o->node_rank, "this machine's index (0 hosts the store)")->capture_default_str();
  sub->add_option("--master-addr", o->master_addr, "address of machine 0")->capture_default_str();
  sub->add_option("--master-port", o->master_port, "port of the store on machine 0")->capture_default_str();
  sub->add_option("--grace-s", o->grace_s, "seconds the others get after SIGTERM, once one failed, before SIGKILL")
      ->capture_default_str();
  sub->add_option("command", o->command, "the meshlm command and its arguments, after --")->required();
  sub->prefix_command();
  return [o] { return run_launch(*o); };
}

}  // namespace meshlm::cli
