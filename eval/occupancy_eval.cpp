#include "eval/occupancy_eval.hpp"

#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "core/number_format.hpp"
#include "data/dataset.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/iso_surface.hpp"
#include "eval/evaluator.hpp"
#include "eval/mesh_viewer.hpp"
#include "eval/report.hpp"
#include "model/model_file.hpp"
#include "model/occupancy.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

// The box the reconstruction grid spans: the prepared uniform queries' box.
constexpr double kBox = 0.55;

// Marching cubes of the predicted occupancy over the mesh's frame.
Mesh reconstruct(MeshLM& model, const DatasetRecord& r, int points, int grid) {
  torch::NoGradGuard no_grad;
  const PointCloud fed = encoder_points(r.points, points);
  const EncoderFrame frame = encoder_frame(r.points);
  const torch::Tensor cloud = torch::from_blob(const_cast<float*>(fed.data()), {1, fed.rows(), 6}, torch::kFloat32).clone();
  const torch::Tensor axis = torch::linspace(-kBox, kBox, grid);
  const std::vector<torch::Tensor> mesh = torch::meshgrid({axis, axis, axis}, "ij");
  torch::Tensor queries = torch::stack({mesh[0], mesh[1], mesh[2]}, -1).reshape({-1, 3});
  const torch::Tensor centre = torch::tensor({frame.centre(0), frame.centre(1), frame.centre(2)});
  queries = (queries - centre) * frame.scale;
  ShapePerceiver& shape = model->point_encoder->shape();
  std::vector<float> values;
  values.reserve(static_cast<std::size_t>(queries.size(0)));
  const long chunk = 32768;
  for (long at = 0; at < queries.size(0); at += chunk) {
    const torch::Tensor q = queries.index({torch::indexing::Slice(at, std::min(at + chunk, queries.size(0)))}).unsqueeze(0);
    const torch::Tensor logits = occupancy_logits(shape, cloud, q).reshape({-1}).contiguous();
    values.insert(values.end(), logits.data_ptr<float>(), logits.data_ptr<float>() + logits.numel());
  }
  return iso_surface(values, grid, -kBox, kBox, 0.0);
}

std::string cell(const Interval& i) {
  return format_fixed(i.mean) + " [" + format_fixed(i.lo) + ", " + format_fixed(i.hi) + "]";
}

void write_report(const OccupancyEvalSummary& s, const OccupancyEvalOptions& o, const std::vector<std::string>& shown) {
  nlohmann::ordered_json j;
  j["checkpoint"] = s.checkpoint;
  j["data"] = s.data;
  j["shapes"] = s.shapes;
  auto interval = [](const Interval& i) { return nlohmann::ordered_json{{"mean", i.mean}, {"lo", i.lo}, {"hi", i.hi}}; };
  j["iou"] = interval(s.iou);
  j["iou_volume"] = interval(s.iou_volume);
  j["accuracy"] = s.accuracy;
  j["loss"] = s.loss;
  write_file_atomically(fs::path(o.out) / "summary.json", j.dump(2) + "\n");
  std::ostringstream csv;
  csv << "uid,iou\n";
  for (std::size_t i = 0; i < s.uids.size(); ++i) csv << s.uids[i] << ',' << format_fixed(s.per_shape_iou[i], 4) << '\n';
  write_file_atomically(fs::path(o.out) / "shapes.csv", csv.str());

  std::ostringstream html, meshes;
  html << "<!doctype html><html><head><meta charset='utf-8'><title>meshlm occupancy</title><style>"
          "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px}"
          "canvas{border:1px solid #ddd;cursor:grab}.pair{display:inline-block;margin:1em;vertical-align:top}</style></head><body>";
  html << "<h1>meshlm occupancy evaluation</h1><p>checkpoint <code>" << html_escape(s.checkpoint) << "</code>, data <code>"
       << html_escape(s.data) << "</code>, " << s.shapes << " shapes.</p>";
  html << "<table><tr><th>IoU (all queries)</th><th>IoU (uniform queries)</th><th>accuracy</th><th>loss</th></tr><tr><td>"
       << cell(s.iou) << "</td><td>" << cell(s.iou_volume) << "</td><td>" << format_fixed(s.accuracy) << "</td><td>"
       << format_fixed(s.loss) << "</td></tr></table>";
  html << "<p>Brackets: 95% bootstrap intervals over shapes. Per shape: <a href='shapes.csv'>shapes.csv</a>.</p>";
  html << "<h2>Ground truth | reconstruction (marching cubes of the predicted occupancy, " << o.grid << "<sup>3</sup>)</h2>";
  meshes << "const MESHES = {";
  const fs::path dir = fs::path(o.out) / "meshes";
  for (std::size_t i = 0; i < shown.size(); ++i) {
    const std::string stem = sample_file_stem(shown[i], i);
    meshes << "'gt" << i << "':" << mesh_json((dir / (stem + ".gt.obj")).string()) << ",'rec" << i
           << "':" << mesh_json((dir / (stem + ".recon.obj")).string()) << ",";
    html << "<div class='pair'><div>" << html_escape(shown[i]) << " (IoU " << format_fixed(s.per_shape_iou[i]) << ")</div>"
         << "<canvas width=260 height=260 data-mesh='gt" << i << "'></canvas><canvas width=260 height=260 data-mesh='rec" << i
         << "'></canvas></div>";
  }
  meshes << "};";
  html << "<script>" << meshes.str() << mesh_viewer_script() << "</script></body></html>\n";
  write_file_atomically(fs::path(o.out) / "report.html", html.str());
}

}  // namespace

OccupancyEvalSummary run_occupancy_evaluation(const OccupancyEvalOptions& options) {
  OccupancyEvalOptions o = options;
  MESHLM_CHECK(!o.data.empty(), "eval-occupancy: no dataset (--data)");
  MESHLM_CHECK(o.grid >= 8 && o.grid <= 256, "eval-occupancy: --grid must be in [8, 256]");
  if (o.points <= 0) o.points = training_points(o.checkpoint, kDefaultEncoderPoints);
  const std::string model_file = resolve_model_file(o.checkpoint);
  const DatasetReader reader(o.data);
  MESHLM_CHECK(reader.layout().occupancy_per_mesh() > 0,
               o.data << ": no occupancy samples (prepared with data.occupancy.enabled: false); prepare it again");
  MeshLM model = load_model(model_file);
  MESHLM_CHECK(model->point_encoder->shape()->has_occupancy_decoder(),
               model_file << ": this model has no occupancy decoder (not a pretraining run: model.encoder.occupancy_decoder)");
  if (o.threads > 0) torch::set_num_threads(o.threads);
  std::error_code ec;
  fs::create_directories(fs::path(o.out) / "meshes", ec);
  MESHLM_CHECK(!ec, o.out << ": cannot create the output folder: " << ec.message());

  LoaderConfig lc;
  lc.batch_size = 1;
  const OccupancyScores scores = score_occupancy(model, o.data, lc, o.limit, o.points, OccupancyWeights{});
  OccupancyEvalSummary s;
  s.checkpoint = model_file;
  s.data = o.data;
  s.shapes = scores.shapes;
  s.accuracy = scores.accuracy;
  s.loss = scores.loss;
  s.uids = scores.uids;
  s.per_shape_iou = scores.per_shape_iou;
  s.iou = bootstrap_mean(scores.per_shape_iou, o.bootstrap);
  s.iou_volume = bootstrap_mean(scores.per_shape_iou_volume, o.bootstrap);
  std::vector<std::string> shown;
  for (long i = 0; i < std::min<long>(o.report_samples, s.shapes); ++i) {
    const DatasetRecord r = reader.read(i);
    const std::string stem = sample_file_stem(r.uid, static_cast<std::size_t>(i));
    write_obj((fs::path(o.out) / "meshes" / (stem + ".gt.obj")).string(), r.mesh);
    const Mesh recon = reconstruct(model, r, o.points, o.grid);
    if (recon.faces.rows() > 0) write_obj((fs::path(o.out) / "meshes" / (stem + ".recon.obj")).string(), recon);
    shown.push_back(r.uid);
  }
  write_report(s, o, shown);
  return s;
}

}  // namespace meshlm
