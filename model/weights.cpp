#include "model/weights.hpp"

#include "core/error.hpp"

namespace meshlm {
namespace {

// Parts of the released checkpoint that MeshAnything never runs at
// generation: the occupancy decoder and the CLIP alignment of the encoder.
bool is_unused_official_tensor(const std::string& name) {
  static const char* kPrefixes[] = {
      "point_encoder.model.shape_model.geo_decoder.",
      "point_encoder.model.shape_projection",
      "point_encoder.model.clip_model.",
      "point_encoder.model.logit_scale",
  };
  for (const char* p : kPrefixes)
    if (name.rfind(p, 0) == 0) return true;
  return false;
}

bool starts_with_any(const std::string& name, const std::vector<std::string>& prefixes) {
  for (const auto& p : prefixes)
    if (name.rfind(p, 0) == 0) return true;
  return false;
}

}  // namespace

std::map<std::string, torch::Tensor> module_tensors(const torch::nn::Module& module) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : module.named_parameters(true)) out[p.key()] = p.value();
  for (const auto& b : module.named_buffers(true)) out[b.key()] = b.value();
  return out;
}

void save_weights(const torch::nn::Module& module, const std::string& path,
                  const std::map<std::string, std::string>& metadata) {
  write_safetensors(path, module_tensors(module), metadata);
}

WeightLoadReport load_weights(torch::nn::Module& module, const SafetensorsFile& file, const std::string& source,
                              const std::vector<std::string>& may_miss) {
  WeightLoadReport report;
  std::map<std::string, torch::Tensor> targets = module_tensors(module);
  for (const auto& [name, tensor] : file.tensors) {
    auto it = targets.find(name);
    if (it == targets.end()) {
      MESHLM_CHECK(is_unused_official_tensor(name), source << ": tensor '" << name << "' has no place in this model "
                                                           << "(a checkpoint of another model or config?)");
      report.ignored.push_back(name);
      continue;
    }
    MESHLM_CHECK(it->second.sizes() == tensor.sizes(), source << ": tensor '" << name << "' has shape " << tensor.sizes()
                                                              << ", the model expects " << it->second.sizes());
    torch::NoGradGuard no_grad;
    it->second.copy_(tensor.to(it->second.scalar_type()));
  }
  for (const auto& [name, tensor] : targets) {
    if (file.tensors.count(name)) continue;
    MESHLM_CHECK(starts_with_any(name, may_miss), source << ": tensor '" << name << "' is missing");
    report.missing.push_back(name);
  }
  return report;
}

}  // namespace meshlm
