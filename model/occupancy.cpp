#include "model/occupancy.hpp"

#include "core/error.hpp"
#include "model/autocast.hpp"

namespace meshlm {

using torch::indexing::Slice;

OccupancyBatch to_occupancy_batch(const std::vector<Sample>& samples, int points) {
  MESHLM_CHECK(!samples.empty(), "an occupancy batch needs samples");
  OccupancyBatch b;
  std::vector<torch::Tensor> clouds, queries, labels;
  for (const auto& s : samples) {
    MESHLM_CHECK(s.queries.rows() > 0 && static_cast<std::size_t>(s.queries.rows()) == s.labels.size(),
                 s.uid << ": no occupancy queries in the sample");
    const int n = std::min<int>(points, static_cast<int>(s.points.rows()));
    clouds.push_back(torch::from_blob(const_cast<float*>(s.points.data()), {n, 6}, torch::kFloat32).clone());
    queries.push_back(torch::from_blob(const_cast<float*>(s.queries.data()), {s.queries.rows(), 3}, torch::kFloat32).clone());
    labels.push_back(torch::from_blob(const_cast<std::uint8_t*>(s.labels.data()), {static_cast<long>(s.labels.size())},
                                      torch::kUInt8)
                         .to(torch::kFloat32));
    b.uniform = s.uniform_queries;
  }
  b.points = torch::stack(clouds);
  b.queries = torch::stack(queries);
  b.labels = torch::stack(labels);
  return b;
}

OccupancyLoss occupancy_loss(ShapePerceiver& shape, const OccupancyBatch& b, const OccupancyWeights& w, bool sample_posterior) {
  AutocastOff float32;  // the encoder runs in float32 (layer norm, as in encode_prefix)
  const torch::Tensor features = shape->encode_latents(b.points);
  const ShapePosterior posterior = shape->posterior(features.index({Slice(), Slice(1)}));
  const torch::Tensor z = sample_posterior ? posterior.sample() : posterior.mean;
  OccupancyLoss out;
  out.logits = shape->query_occupancy(b.queries, shape->decode(z));
  const long q = out.logits.size(1);
  const long uniform = std::min<long>(b.uniform, q);
  namespace F = torch::nn::functional;
  torch::Tensor far = torch::zeros({}, out.logits.options()), near = torch::zeros({}, out.logits.options());
  if (uniform > 0)
    far = F::binary_cross_entropy_with_logits(out.logits.index({Slice(), Slice(0, uniform)}),
                                              b.labels.index({Slice(), Slice(0, uniform)}));
  if (uniform < q)
    near = F::binary_cross_entropy_with_logits(out.logits.index({Slice(), Slice(uniform)}), b.labels.index({Slice(), Slice(uniform)}));
  const torch::Tensor kl = posterior.kl().mean();
  out.loss = far + w.near * near + w.kl * kl;
  out.far_bce = far.item<double>();
  out.near_bce = near.item<double>();
  out.kl = kl.item<double>();
  out.queries = b.labels.numel();
  return out;
}

torch::Tensor occupancy_logits(ShapePerceiver& shape, const torch::Tensor& points, const torch::Tensor& queries) {
  AutocastOff float32;
  const torch::Tensor features = shape->encode_latents(points);
  return shape->query_occupancy(queries, shape->to_shape_latents(features.index({Slice(), Slice(1)})));
}

double occupancy_iou(const torch::Tensor& predicted, const torch::Tensor& labels) {
  const torch::Tensor p = predicted > 0.5, l = labels > 0.5;
  const double inter = (p & l).sum().item<double>(), uni = (p | l).sum().item<double>();
  return uni > 0 ? inter / uni : 1.0;
}

OccupancyScores score_occupancy(MeshLM& model, const std::string& data, LoaderConfig loader, long max_batches, int points,
                                const OccupancyWeights& weights) {
  loader.occupancy = true;
  loader.occupancy_queries = 0;  // every stored query scores
  Loader reader(data, loader.for_scoring());
  reader.start_epoch(0);
  const ScoringScope scoring(*model);
  OccupancyScores s;
  double loss_sum = 0, iou_sum = 0, volume_sum = 0, right = 0, total = 0;
  std::vector<Sample> samples;
  for (long i = 0; (max_batches <= 0 || i < max_batches) && reader.next(&samples); ++i) {
    const OccupancyBatch b = to_occupancy_batch(samples, points);
    const OccupancyLoss l = occupancy_loss(model->point_encoder->shape(), b, weights, false);
    const torch::Tensor predicted = (l.logits > 0).to(torch::kFloat32);
    loss_sum += l.loss.item<double>() * static_cast<double>(samples.size());
    for (long k = 0; k < predicted.size(0); ++k) {
      const double iou = occupancy_iou(predicted[k], b.labels[k]);
      iou_sum += iou;
      const double volume = occupancy_iou(predicted[k].index({Slice(0, b.uniform)}), b.labels[k].index({Slice(0, b.uniform)}));
      volume_sum += volume;
      s.per_shape_iou_volume.push_back(volume);
      s.uids.push_back(samples[static_cast<std::size_t>(k)].uid);
      s.per_shape_iou.push_back(iou);
    }
    right += (predicted == b.labels).sum().item<double>();
    total += static_cast<double>(b.labels.numel());
    s.shapes += static_cast<long>(samples.size());
  }
  MESHLM_CHECK(s.shapes > 0, data << ": no shapes to score occupancy on");
  const double n = static_cast<double>(s.shapes);
  s.loss = loss_sum / n;
  s.iou = iou_sum / n;
  s.iou_volume = volume_sum / n;
  s.accuracy = right / total;
  return s;
}

}  // namespace meshlm
