// The subcommands that need LibTorch. `meshlm` lists them in its help and
// hands them, arguments unchanged, to `meshlm-torch` beside it, so that the
// other commands start without loading LibTorch (about half a second).
#pragma once

#include <cstring>

namespace meshlm::cli {

struct TorchCommand {
  const char* name;
  const char* description;
};

inline constexpr TorchCommand kTorchCommands[] = {
    {"generate", "Generate a mesh for a point cloud or a mesh"},
    {"init-model", "Write a freshly initialised model for a config"},
    {"train", "Train a MeshLM from a run config"},
    {"eval", "Evaluate a checkpoint: generate, measure, report"},
    {"eval-occupancy", "Evaluate a pretrained encoder: occupancy IoU and reconstructions"},
    {"sweep", "Train and evaluate the variants of a sweep (configs/sweeps/*.yaml)"},
    {"self-sample", "A model's best samples on training clouds, soups dropped, mixed with the real meshes"},
};

// The description of a torch command; `name` must be one of them.
inline const char* torch_command_description(const char* name) {
  for (const auto& c : kTorchCommands)
    if (std::strcmp(c.name, name) == 0) return c.description;
  return "";
}

}  // namespace meshlm::cli
