#include "model/teacher_forcing.hpp"

#include <cmath>

#include "model/autocast.hpp"

namespace meshlm {

SampleBatch to_sample_batch(const std::vector<Sample>& samples, int points, bool packed, bool references) {
  SampleBatch b;
  std::vector<Encoded> encoded;
  std::vector<torch::Tensor> clouds;
  for (const auto& s : samples) {
    encoded.push_back(s.encoded);
    const int n = std::min<int>(points, static_cast<int>(s.points.rows()));
    clouds.push_back(torch::from_blob(const_cast<float*>(s.points.data()), {n, 6}, torch::kFloat32).clone());
    b.faces.push_back(s.faces);
    if (references) b.references.push_back(s.reference);
  }
  b.points = torch::stack(clouds);
  if (packed) {
    b.packed = make_packed_tokens(encoded);
  } else {
    b.tokens = make_token_batch(encoded);
  }
  return b;
}

LossOutput sample_batch_loss(MeshLM& model, const SampleBatch& b, bool packed, const torch::Tensor& face_ids) {
  if (model->config().has_reference()) return model->forward_packed(b.points, b.packed, face_ids, b.references);
  return packed ? model->forward_packed(b.points, b.packed, face_ids) : model->forward(b.points, b.tokens, face_ids);
}

TeacherForcedLoss teacher_forced_loss(MeshLM& model, const std::string& data, LoaderConfig loader, long max_batches,
                                      int points, bool bfloat16) {
  Loader reader(data, loader.for_scoring());
  reader.start_epoch(0);
  const ScoringScope scoring(*model);
  TeacherForcedLoss result;
  double loss_sum = 0;
  std::vector<Sample> samples;
  for (long i = 0; (max_batches <= 0 || i < max_batches) && reader.next(&samples); ++i) {
    const bool references = model->config().has_reference();
    const SampleBatch b = to_sample_batch(samples, points, references, references);
    torch::Tensor face_ids;
    if (model->config().face_count_condition) face_ids = model->face_count_ids(b.faces, false);
    AutocastScope autocast(bfloat16);
    const LossOutput out = sample_batch_loss(model, b, false, face_ids);
    loss_sum += out.loss.item<double>() * static_cast<double>(out.tokens);
    result.tokens += out.tokens;
    result.samples += static_cast<long>(samples.size());
  }
  result.mean_loss = result.tokens > 0 ? loss_sum / static_cast<double>(result.tokens) : std::nan("");
  return result;
}

}  // namespace meshlm
