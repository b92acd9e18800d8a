#include "core/machine_share.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace meshlm {

namespace fs = std::filesystem;

namespace {

bool alive(long pid) { return pid > 0 && (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

std::string default_dir() {
  if (const char* d = std::getenv("MESHLM_SHARE_DIR"); d && *d) return d;
  std::error_code ec;
  if (fs::is_directory("/dev/shm", ec)) return "/dev/shm/meshlm-runs";
  return (fs::temp_directory_path(ec) / "meshlm-runs").string();
}

}  // namespace

MachineShare::MachineShare(int cores, const std::string& dir) : cores_(std::max(1, cores)), dir_(dir.empty() ? default_dir() : dir) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  fs::permissions(dir_, fs::perms::all | fs::perms::sticky_bit, ec);  // shared by every user, as /tmp
  // <pid>-<n>: one process may hold several (tests run trainings in turn).
  static std::atomic<int> counter{0};
  const std::string path = (fs::path(dir_) / (std::to_string(getpid()) + "-" + std::to_string(counter++))).string();
  std::ofstream(path) << getpid() << "\n";
  if (fs::exists(path, ec)) mine_ = path;
}

MachineShare::~MachineShare() {
  std::error_code ec;
  if (!mine_.empty()) fs::remove(mine_, ec);
}

int MachineShare::threads() const {
  if (mine_.empty()) return cores_;
  long runs = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    char* end = nullptr;
    const std::string name = e.path().filename().string();
    const long pid = std::strtol(name.c_str(), &end, 10);
    if (end == name.c_str() || (*end != '\0' && *end != '-')) continue;
    if (alive(pid)) {
      ++runs;
    } else {
      std::error_code ignore;
      fs::remove(e.path(), ignore);
    }
  }
  return std::max<int>(1, cores_ / static_cast<int>(std::max<long>(1, runs)));
}

}  // namespace meshlm
