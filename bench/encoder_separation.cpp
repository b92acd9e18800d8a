// How far apart a trained encoder keeps the shapes of a dataset: for every
// record, the encoder's latents (and the decoder's prefix) from the points
// training feeds it; printed: their mean norm, spread about the mean, and
// the mean distance from each shape to its nearest other shape. Written to
// test whether runs that choose a wrong first token (eval's
// first_token_wrong) have collapsed shapes together: in the CPU study they
// do not, cleanly (a run copying all 32 shapes had one of the smallest
// nearest-other distances), so read it as a description, not a predictor.
//
//   build/bench/encoder_separation CHECKPOINT DATA.h5 [POINTS=1024]
#include <torch/torch.h>

#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/mesh/point_cloud.hpp"
#include "model/model_file.hpp"

using namespace meshlm;

namespace {

void print_separation(const char* what, const std::vector<torch::Tensor>& rows) {
  const torch::Tensor p = torch::stack(rows).to(torch::kFloat64);  // (N, D)
  const double norm = p.norm(2, 1).mean().item<double>();
  const double spread = (p - p.mean(0, true)).norm(2, 1).mean().item<double>();
  torch::Tensor d = torch::cdist(p, p) + torch::eye(p.size(0), torch::kFloat64) * 1e30;
  const double nearest = std::get<0>(d.min(1)).mean().item<double>();
  std::printf("%-16s mean norm %9.3f   spread about the mean %9.3f (%.3f of the norm)   mean nearest other %9.3f\n",
              what, norm, spread, spread / norm, nearest);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    MESHLM_CHECK(argc == 3 || argc == 4, "usage: encoder_separation CHECKPOINT DATA.h5 [POINTS=1024]");
    const int points = argc == 4 ? std::atoi(argv[3]) : 1024;
    torch::set_num_threads(1);
    MeshLM model = load_model(argv[1]);
    model->eval();
    torch::NoGradGuard no_grad;
    DatasetReader reader(argv[2]);
    MESHLM_CHECK(reader.size() >= 2, argv[2] << ": needs at least two records");
    std::vector<torch::Tensor> latents, prefixes;
    for (long i = 0; i < reader.size(); ++i) {
      PointCloud cloud = encoder_points(reader.read(i).points, points);
      const torch::Tensor x = torch::from_blob(cloud.data(), {1, cloud.rows(), 6}, torch::kFloat32).clone();
      latents.push_back(model->point_encoder->shape()->encode_latents(x).flatten());
      prefixes.push_back(model->encode_prefix(x, {}).flatten());
    }
    std::printf("%s on %s: %ld shapes, %d points each\n", argv[1], argv[2], reader.size(), points);
    print_separation("encoder latents", latents);
    print_separation("decoder prefix", prefixes);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "encoder_separation: %s\n", e.what());
    return 1;
  }
}
