// The retrieved-mesh fit flags that `generate` and `eval` share.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace meshlm::cli {

inline void add_retrieval_fit_flags(CLI::App* sub, std::string* fit, double* scale) {
  sub->add_option("--retrieval-fit", *fit,
                  "none; stretch: the retrieved mesh (and a model.reference model's reference) stretched per axis toward "
                  "the input cloud, never the truth; stretch-snap: then its vertices far from the cloud moved onto it")
      ->capture_default_str();
  sub->add_option("--retrieval-fit-scale", *scale, "with --retrieval-fit stretch or stretch-snap: each axis's factor within 1 / (1 + S) .. 1 + S")
      ->capture_default_str();
}

}  // namespace meshlm::cli
