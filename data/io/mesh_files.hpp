// Finding the mesh files under the paths a user names.
#pragma once

#include <string>
#include <vector>

namespace meshlm {

struct PathProblem {
  std::string path;
  std::string reason;
};

// Files are taken as given; folders are searched recursively for files that
// is_mesh_file accepts, in sorted order. Paths that do not exist are
// reported in `problems` rather than thrown, so one typo does not stop a run.
std::vector<std::string> collect_mesh_files(const std::vector<std::string>& paths, std::vector<PathProblem>* problems);

}  // namespace meshlm
