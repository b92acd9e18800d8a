// Child processes for sweeps and `meshlm launch`: start with arguments,
// optional extra environment and a log file, wait for any one to finish with
// its exit status, wall time and peak resident memory.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace meshlm {

struct ChildProcess {
  pid_t pid = -1;
  std::chrono::steady_clock::time_point started;
};

// `log`: stdout and stderr go there (appended); empty: inherited.
// `env`: NAME=value entries added to (or replacing in) this process's environment.
ChildProcess spawn_child(const std::vector<std::string>& args, const std::string& log,
                         const std::vector<std::string>& env = {});

struct ChildExit {
  pid_t pid = -1;
  int exit_code = -1;   // 128 + signal when killed by one
  double seconds = 0;
  double peak_mb = 0;   // the child's maximum resident set
};

// Waits for one of `children` to end and removes it from the list.
ChildExit wait_any(std::vector<ChildProcess>* children);
// The same for at most `seconds`: nothing when none ended by then.
std::optional<ChildExit> wait_any_for(std::vector<ChildProcess>* children, double seconds);

// The path of the running executable (/proc/self/exe).
std::string current_executable();

}  // namespace meshlm
