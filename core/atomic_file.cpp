#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.hpp"

namespace meshlm {

namespace fs = std::filesystem;

std::string free_space_note(const fs::path& path) {
  struct statvfs s {};
  std::error_code ec;
  const fs::path dir = fs::is_directory(path, ec) ? path : path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (::statvfs(dir.c_str(), &s) != 0) return "";
  const double mb = static_cast<double>(s.f_bavail) * static_cast<double>(s.f_frsize) / 1e6;
  return " (" + std::to_string(static_cast<long long>(mb)) + " MB free in " + dir.string() + ")";
}

fs::path temporary_path_for(const fs::path& path) { return fs::path(path.string() + ".tmp"); }

void fsync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void move_into_place(const fs::path& from, const fs::path& to) {
  fsync_path(from);
  std::error_code ec;
  if (fs::is_directory(from)) fs::remove_all(to, ec);
  fs::rename(from, to, ec);
  MESHLM_CHECK(!ec, to.string() << ": cannot move " << from.string() << " into place: " << ec.message());
  fsync_path(to.has_parent_path() ? to.parent_path() : fs::path("."));
}

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = temporary_path_for(path);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      MESHLM_CHECK(out.good(), path.string() << ": cannot open " << tmp.string() << " for writing: " << std::strerror(errno));
      write(out);
      out.flush();
      MESHLM_CHECK(out.good(), path.string() << ": write failed" << free_space_note(path));
    }
    move_into_place(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  write_file_atomically(path, [&](std::ostream& out) { out.write(contents.data(), static_cast<std::streamsize>(contents.size())); });
}

}  // namespace meshlm
