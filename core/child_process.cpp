#include "core/child_process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <thread>

#include "core/error.hpp"

extern char** environ;

namespace meshlm {

ChildProcess spawn_child(const std::vector<std::string>& args, const std::string& log, const std::vector<std::string>& env) {
  MESHLM_CHECK(!args.empty(), "spawn_child: no program");
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // This environment with `env` on top.
  std::vector<std::string> merged;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(env.begin(), env.end(), [&](const std::string& x) { return x.rfind(name + "=", 0) == 0; });
    if (!replaced) merged.push_back(entry);
  }
  merged.insert(merged.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (auto& e : merged) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  }
  ChildProcess child;
  child.started = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&child.pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  MESHLM_CHECK(rc == 0, args[0] << ": cannot start: " << std::strerror(rc));
  return child;
}

namespace {

ChildExit ended(std::vector<ChildProcess>* children, pid_t pid, int status, const rusage& usage) {
  auto it = std::find_if(children->begin(), children->end(), [&](const ChildProcess& c) { return c.pid == pid; });
  ChildExit out;
  out.pid = pid;
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  out.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
  if (it != children->end()) {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
    children->erase(it);
  }
  return out;
}

}  // namespace

ChildExit wait_any(std::vector<ChildProcess>* children) {
  MESHLM_CHECK(!children->empty(), "wait_any: no child is running");
  int status = 0;
  rusage usage{};
  pid_t pid;
  do {
    pid = wait4(-1, &status, 0, &usage);
  } while (pid < 0 && errno == EINTR);
  MESHLM_CHECK(pid > 0, "wait for a child process failed: " << std::strerror(errno));
  return ended(children, pid, status, usage);
}

std::optional<ChildExit> wait_any_for(std::vector<ChildProcess>* children, double seconds) {
  MESHLM_CHECK(!children->empty(), "wait_any_for: no child is running");
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    int status = 0;
    rusage usage{};
    const pid_t pid = wait4(-1, &status, WNOHANG, &usage);
    if (pid > 0) return ended(children, pid, status, usage);
    MESHLM_CHECK(pid == 0 || errno == EINTR, "wait for a child process failed: " << std::strerror(errno));
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string current_executable() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

}  // namespace meshlm
