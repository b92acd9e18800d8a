#include "trainer/metrics_log.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/svg_plot.hpp"

namespace meshlm {

namespace {

std::string to_json_line(const MetricsLine& m) {
  nlohmann::ordered_json j = {{"step", m.step}, {"loss", m.loss}, {"lr", m.lr}, {"train_tokens", m.train_tokens}};
  if (m.seconds_per_step > 0) {
    j["tokens_per_s"] = m.tokens_per_s;
    j["s_per_step"] = m.seconds_per_step;
    if (!m.precision.empty()) j["precision"] = m.precision;
  }
  if (m.has_val) {
    j["val_loss"] = m.val_loss;
    if (m.has_iou) j["val_iou"] = m.val_iou;
    else j["val_perplexity"] = m.val_perplexity;
  }
  return j.dump();
}

}  // namespace

std::vector<std::pair<std::string, double>> tensorboard_scalars(const MetricsLine& m) {
  std::vector<std::pair<std::string, double>> v = {
      {"train/loss", m.loss}, {"train/lr", m.lr}, {"train/train_tokens", static_cast<double>(m.train_tokens)}};
  if (m.seconds_per_step > 0) {
    v.emplace_back("train/tokens_per_s", m.tokens_per_s);
    v.emplace_back("train/s_per_step", m.seconds_per_step);
  }
  if (m.has_val) {
    v.emplace_back("val/loss", m.val_loss);
    if (m.has_iou) v.emplace_back("val/iou", m.val_iou);
    else v.emplace_back("val/perplexity", m.val_perplexity);
  }
  return v;
}

std::vector<MetricsLine> read_metrics(const std::string& path) {
  std::vector<MetricsLine> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) continue;  // a line cut by a crash
    MetricsLine m;
    m.step = j.value("step", 0L);
    m.loss = j.value("loss", 0.0);
    m.lr = j.value("lr", 0.0);
    m.tokens_per_s = j.value("tokens_per_s", 0.0);
    m.seconds_per_step = j.value("s_per_step", 0.0);
    m.precision = j.value("precision", std::string());
    m.train_tokens = j.value("train_tokens", 0L);
    if (j.contains("val_loss")) {
      m.has_val = true;
      m.val_loss = j["val_loss"];
      m.val_perplexity = j.value("val_perplexity", 0.0);
      m.has_iou = j.contains("val_iou");
      m.val_iou = j.value("val_iou", 0.0);
    }
    out.push_back(m);
  }
  return out;
}

MetricsLog::MetricsLog(const std::string& run_dir, long resume_step)
    : path_((std::filesystem::path(run_dir) / "metrics.jsonl").string()),
      svg_((std::filesystem::path(run_dir) / "loss.svg").string()) {
  if (resume_step > 0) {
    for (const auto& m : read_metrics(path_))
      if (m.step <= resume_step) lines_.push_back(m);
  }
  write_file_atomically(path_, [&](std::ostream& out) {
    for (const auto& m : lines_) out << to_json_line(m) << "\n";
  });
  // One event file holding what metrics.jsonl holds: an earlier one (which
  // may hold steps past the checkpoint resumed from) is replaced.
  const std::filesystem::path dir(run_dir);
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename().string().rfind("events.out.tfevents.", 0) == 0) std::filesystem::remove(entry.path());
  events_ = std::make_unique<EventFileWriter>(run_dir);
  const double now = wall_seconds();
  for (const auto& m : lines_) events_->scalars(m.step, tensorboard_scalars(m), now);
  events_->flush();
}

MetricsLog::~MetricsLog() = default;

void MetricsLog::append(const MetricsLine& m) {
  lines_.push_back(m);
  std::ofstream out(path_, std::ios::app);
  out << to_json_line(m) << "\n";
  out.flush();
  MESHLM_CHECK(out.good(), path_ << ": cannot append step " << m.step << free_space_note(path_)
                                 << "; the newest checkpoint is kept: free space, then rerun with --resume");
  events_->scalars(m.step, tensorboard_scalars(m), wall_seconds());
  events_->flush();
}

void MetricsLog::write_curve() const {
  if (lines_.empty()) return;
  PlotSeries train{"train", "steelblue"}, val{"validation", "darkorange"};
  val.width = 2;
  for (const auto& m : lines_) {
    train.x.push_back(static_cast<double>(m.step));
    train.y.push_back(m.loss);
    if (m.has_val) {
      val.x.push_back(static_cast<double>(m.step));
      val.y.push_back(m.val_loss);
    }
  }
  write_file_atomically(svg_, svg_line_plot("loss", "step", {train, val}));
}

}  // namespace meshlm
