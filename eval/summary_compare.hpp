// Rows of several evaluations side by side (`meshlm compare`), read from
// their summary.json files: the generation's CD against its sampling floor,
// condition accuracy, face counts and failures, each mean with its interval.
#pragma once

#include <string>
#include <vector>

namespace meshlm {

struct NamedEval {
  std::string name;    // the row's label
  std::string folder;  // an eval output folder (holds summary.json)
};

// A Markdown table; an unreadable or malformed summary.json is an error
// naming the file.
std::string compare_evaluations(const std::vector<NamedEval>& evals);

}  // namespace meshlm
