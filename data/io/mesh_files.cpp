#include "data/io/mesh_files.hpp"

#include <algorithm>
#include <filesystem>

#include "data/io/mesh_io.hpp"

namespace meshlm {

std::vector<std::string> collect_mesh_files(const std::vector<std::string>& paths, std::vector<PathProblem>* problems) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(p, fs::directory_options::skip_permission_denied, ec);
           it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec) break;
        if (it->is_regular_file(ec) && is_mesh_file(it->path().string())) found.push_back(it->path().string());
      }
      if (ec) problems->push_back({p, "cannot list folder: " + ec.message()});
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(p, ec)) {
      files.push_back(p);
    } else {
      problems->push_back({p, "no such file or folder"});
    }
  }
  return files;
}

}  // namespace meshlm
