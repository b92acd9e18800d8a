#include "data/loader.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "core/settings_table.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/quantize.hpp"
#include "data/reference_corruption.hpp"

namespace meshlm {

LoaderConfig LoaderConfig::read(ConfigReader r) {
  LoaderConfig c;
  read_settings(r, [&](auto&& f) { for_each_setting(c, f); });
  c.validate();
  return c;
}

void LoaderConfig::validate() const {
  MESHLM_CHECK(batch_size >= 1, "loader.batch_size must be at least 1");
  MESHLM_CHECK(scale_min > 0 && scale_max >= scale_min, "loader.augment.scale_min/scale_max out of order");
  MESHLM_CHECK(shift_scale >= 0, "loader.augment.shift_scale must not be negative, got " << shift_scale);
  MESHLM_CHECK(max_seq_ratio > 0, "loader.max_seq_ratio must be positive, got " << max_seq_ratio);
  MESHLM_CHECK(prefetch >= 1, "loader.prefetch must be at least 1, got " << prefetch);
  MESHLM_CHECK(world_size >= 1 && rank >= 0 && rank < world_size, "bad rank " << rank << " of " << world_size);
  MESHLM_CHECK(tokens_per_batch >= 0 && prefix_tokens >= 0, "train.tokens_per_batch must not be negative");
  // Ranks would cut their shards into different numbers of batches, and the
  // checkpoint's position in the epoch is rank 0's.
  MESHLM_CHECK(tokens_per_batch == 0 || world_size == 1,
               "train.tokens_per_batch works with one process only so far; use train.batch_size with train.pack: true");
  MESHLM_CHECK(reference_corrupt_share >= 0 && reference_corrupt_share <= 1,
               "loader.reference_corrupt_share must be in [0, 1], got " << reference_corrupt_share);
  MESHLM_CHECK(is_retrieval_fit(reference_fit), "loader.reference_fit must be " << kRetrievalFits << ", got '" << reference_fit << "'");
  const ReferenceCorruption& rc = reference_corruption;
  MESHLM_CHECK(rc.drop_faces >= 0 && rc.drop_faces < 1,
               "loader.reference_corruption.drop_faces must be in [0, 1), got " << rc.drop_faces);
  MESHLM_CHECK(rc.jitter >= 0 && rc.max_degrees >= 0 && rc.max_shift >= 0 && rc.max_scale >= 0,
               "loader.reference_corruption: jitter, max_degrees, max_shift and max_scale must not be negative");
  MESHLM_CHECK(!reference || !occupancy, "model.reference trains meshes, not occupancy");
}

Loader::Loader(const std::string& dataset, const LoaderConfig& config)
    : config_(config), reader_(std::make_unique<DatasetReader>(dataset)) {
  config_.validate();
  tokenizer_ = make_tokenizer(config.tokenizer, config.tokenizer_options);
  if (config_.reference && !config_.reference_is_target) index_references();
}

void Loader::index_references() {
  if (!config_.reference_data.empty() && config_.reference_data != reader_->path())
    reference_reader_ = std::make_unique<DatasetReader>(config_.reference_data);
  const DatasetReader& refs = reference_reader_ ? *reference_reader_ : *reader_;
  std::map<std::string, long> by_uid;
  for (long i = 0; i < refs.size(); ++i) by_uid.emplace(refs.read(i).uid, i);
  std::map<std::string, const ReferenceNeighbours::Row*> rows;
  for (const ReferenceNeighbours::Row& r : config_.reference_table.rows) rows.emplace(r.uid, &r);
  const bool same = !reference_reader_;
  reference_indices_.resize(static_cast<std::size_t>(reader_->size()));
  for (long i = 0; i < reader_->size(); ++i) {
    const std::string uid = reader_->read(i).uid;
    const auto row = rows.find(uid);
    MESHLM_CHECK(row != rows.end(), reader_->path() << ": record " << i << " ('" << uid
                                                    << "') has no row in the neighbours file (meshlm neighbours writes it)");
    for (const std::string& n : row->second->neighbours) {
      const auto at = by_uid.find(n);
      MESHLM_CHECK(at != by_uid.end(), "the neighbours of '" << uid << "' name '" << n << "', which is not in " << refs.path()
                                                              << ": references come from the training split only");
      MESHLM_CHECK(!(same && at->second == i), "the neighbours of '" << uid << "' name the record itself");
      reference_indices_[static_cast<std::size_t>(i)].push_back(at->second);
    }
  }
}

void Loader::make_reference(long index, int epoch, const Mesh& own, const Eigen::Matrix3d& linear, const Eigen::Vector3d& shift,
                            Sample* out) const {
  // Its own stream: the sample's augmentation draws stay what they were without references.
  std::seed_seq seq{static_cast<std::uint64_t>(config_.seed), static_cast<std::uint64_t>(epoch),
                    static_cast<std::uint64_t>(index), std::uint64_t{17}};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Mesh m;
  if (config_.reference_is_target || u(rng) < config_.reference_corrupt_share) {
    m = config_.reference_is_target ? own : corrupt_reference(own, rng, config_.reference_corruption);
    out->reference_is_copy = true;
    out->reference_uid = out->uid;
  } else {
    const std::vector<long>& choices = reference_indices_[static_cast<std::size_t>(index)];
    const std::size_t pick = config_.reference_draw ? static_cast<std::size_t>(u(rng) * static_cast<double>(choices.size())) % choices.size() : 0;
    DatasetRecord r = (reference_reader_ ? *reference_reader_ : *reader_).read(choices[pick]);
    m = std::move(r.mesh);
    out->reference_uid = r.uid;
  }
  // The sample's own augmentation, so that reference and target stand as
  // they do in evaluation: both in the frame of the stored meshes.
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) m.vertices.row(i) = (linear * m.vertices.row(i).transpose() + shift).transpose();
  const Eigen::RowVector3d extent = m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff();
  if (m.faces.rows() == 0 || !(extent.maxCoeff() > 0)) return;
  const QuantizedMesh q = clean(quantize(normalize_to_unit_box(m), config_.tokenizer_options.bins));
  if (q.faces.rows() == 0) return;
  Encoded e = tokenizer_->encode(q);
  // Cut whole, never mid-face: a reference too long for the positions is left out.
  if (config_.max_tokens > 0 && static_cast<long>(e.tokens.size()) > config_.max_tokens) return;
  out->reference = std::move(e);
}

Loader::~Loader() { stop(); }

long Loader::samples_per_rank() const {
  return config_.world_size > 1 ? reader_->size() / config_.world_size : reader_->size();
}


LoaderStats Loader::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::vector<Eigen::Index> Loader::query_rows(int uniform, int total, long index, int epoch) const {
  std::vector<Eigen::Index> rows;
  const int want = config_.occupancy_queries;
  if (want <= 0 || want >= total) {
    for (int i = 0; i < total; ++i) rows.push_back(i);
    return rows;
  }
  // Its own stream, so that the augmentation draws stay what they were.
  std::seed_seq seq{static_cast<std::uint64_t>(config_.seed), static_cast<std::uint64_t>(epoch),
                    static_cast<std::uint64_t>(index), std::uint64_t{13}};
  std::mt19937_64 rng(seq);
  const int from_uniform = std::min(uniform, std::max(want / 2, want - (total - uniform)));
  auto pick = [&](int begin, int end, int count) {
    std::vector<Eigen::Index> all;
    for (int i = begin; i < end; ++i) all.push_back(i);
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(static_cast<std::size_t>(count));
    std::sort(all.begin(), all.end());
    rows.insert(rows.end(), all.begin(), all.end());
  };
  pick(0, uniform, from_uniform);
  pick(uniform, total, want - from_uniform);
  return rows;
}

bool Loader::make_sample(long index, int epoch, Sample* out) const {
  DatasetRecord r = reader_->read(index);
  std::seed_seq seq{static_cast<std::uint64_t>(config_.seed), static_cast<std::uint64_t>(epoch),
                    static_cast<std::uint64_t>(index)};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // The same affine map for mesh and points: scale, rotate about y, then
  // shift within the room left in the box, then back into [-0.5, 0.5].
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  if (config_.augment) {
    Eigen::Vector3d s;
    for (int k = 0; k < 3; ++k) s(k) = config_.scale_min + (config_.scale_max - config_.scale_min) * u(rng);
    Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
    if (config_.rotate) rot = Eigen::AngleAxisd(2 * M_PI * u(rng), Eigen::Vector3d::UnitY()).toRotationMatrix();
    linear = rot * s.asDiagonal();
    for (int k = 0; k < 3; ++k) shift(k) = config_.shift_scale * (2 * u(rng) - 1);
  }
  Mesh m = r.mesh;
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i) m.vertices.row(i) = (linear * m.vertices.row(i).transpose() + shift).transpose();
  // Re-normalize as the reference does: box centre to 0, longest side to 1.
  const Eigen::RowVector3d lo = m.vertices.colwise().minCoeff(), hi = m.vertices.colwise().maxCoeff();
  const Eigen::RowVector3d centre = (lo + hi) / 2;
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0)) return false;
  Encoded e;
  if (!config_.occupancy) {
    m = normalize_to_unit_box(m);
    const QuantizedMesh q = clean(quantize(m, config_.tokenizer_options.bins));
    if (q.faces.rows() == 0) return false;
    e = tokenizer_->encode(q);
    const double ratio = static_cast<double>(e.tokens.size()) / (9.0 * static_cast<double>(q.faces.rows()));
    if (ratio >= config_.max_seq_ratio) return false;
    if (config_.max_tokens > 0 && static_cast<long>(e.tokens.size()) > config_.max_tokens) return false;
    out->faces = static_cast<int>(q.faces.rows());
  } else {
    MESHLM_CHECK(!r.occupancy.labels.empty(), reader_->path() << ": no occupancy samples (prepared with "
                                                              << "data.occupancy.enabled: false); prepare it again");
  }
  PointCloud p = r.points;
  if (config_.resample_points) {
    // Its own stream: augmentation draws stay what they were without it.
    std::seed_seq points_seq{static_cast<std::uint64_t>(config_.seed), static_cast<std::uint64_t>(epoch),
                             static_cast<std::uint64_t>(index), std::uint64_t{11}};
    std::mt19937_64 points_rng(points_seq);
    std::vector<Eigen::Index> order(static_cast<std::size_t>(p.rows()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::shuffle(order.begin(), order.end(), points_rng);
    PointCloud shuffled(p.rows(), 6);
    for (Eigen::Index i = 0; i < p.rows(); ++i) shuffled.row(i) = p.row(order[static_cast<std::size_t>(i)]);
    p = std::move(shuffled);
  }
  const Eigen::Matrix3d normal_map = linear.inverse().transpose();
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    const Eigen::Vector3d x = (linear * p.row(i).leftCols<3>().transpose().cast<double>() + shift - centre.transpose()) / extent;
    Eigen::Vector3d n = normal_map * p.row(i).rightCols<3>().transpose().cast<double>();
    if (n.norm() > 0) n.normalize();
    p.row(i) << static_cast<float>(x(0)), static_cast<float>(x(1)), static_cast<float>(x(2)), static_cast<float>(n(0)),
        static_cast<float>(n(1)), static_cast<float>(n(2));
  }
  out->uid = r.uid;
  out->encoded = std::move(e);
  if (config_.reference) make_reference(index, epoch, r.mesh, linear, shift, out);
  const EncoderFrame frame = encoder_frame(p);
  out->points = normalize_for_encoder(p);
  if (config_.occupancy) {
    const int uniform = reader_->layout().occupancy.uniform;
    const std::vector<Eigen::Index> rows = query_rows(uniform, static_cast<int>(r.occupancy.points.rows()), index, epoch);
    out->queries.resize(static_cast<Eigen::Index>(rows.size()), 3);
    out->labels.resize(rows.size());
    out->uniform_queries = 0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Eigen::Index i = rows[k];
      const Eigen::Vector3d x =
          (linear * r.occupancy.points.row(i).transpose().cast<double>() + shift - centre.transpose()) / extent;
      out->queries.row(static_cast<Eigen::Index>(k)) = (x.transpose().cast<float>() - frame.centre) * frame.scale;
      out->labels[k] = r.occupancy.labels[static_cast<std::size_t>(i)];
      out->uniform_queries += i < uniform;
    }
  }
  return true;
}

void Loader::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  stopping_ = false;
  queue_.clear();
}

void Loader::start_epoch(int epoch, long skip_samples) {
  stop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = false;
    error_.clear();
    position_ = skip_samples;
  }
  thread_ = std::thread([this, epoch, skip_samples] { produce(epoch, skip_samples); });
}

void Loader::produce(int epoch, long skip) {
  try {
    std::vector<long> order(reader_->size());
    std::iota(order.begin(), order.end(), 0);
    if (config_.shuffle) {
      std::seed_seq seq{static_cast<std::uint64_t>(config_.seed), static_cast<std::uint64_t>(epoch), std::uint64_t{7}};
      std::mt19937_64 rng(seq);
      std::shuffle(order.begin(), order.end(), rng);
    }
    std::vector<long> mine;
    // Ranks take every world_size-th sample of the shuffled order.
    for (long k = 0; k < samples_per_rank(); ++k) mine.push_back(order[static_cast<std::size_t>(k * config_.world_size + config_.rank)]);
    std::vector<Sample> batch;
    long cost = 0;
    // Queues the batch that ends before sample `position`; false when stopped.
    auto emit = [&](long position) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stopping_ || static_cast<int>(queue_.size()) < config_.prefetch; });
      if (stopping_) return false;
      // With several ranks an empty batch (all dropped) is still a step.
      if (!batch.empty() || config_.world_size > 1) queue_.emplace_back(position, std::move(batch));
      batch.clear();
      cost = 0;
      cv_.notify_all();
      return true;
    };
    const bool by_tokens = config_.tokens_per_batch > 0;
    const long n = static_cast<long>(mine.size());
    for (long k = skip; k < n; ++k) {
      Sample s;
      const bool ok = make_sample(mine[static_cast<std::size_t>(k)], epoch, &s);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++(ok ? stats_.samples : stats_.dropped);
        if (ok && config_.reference && s.reference.tokens.empty()) ++stats_.empty_references;
      }
      if (ok && by_tokens) {
        long c = config_.prefix_tokens + static_cast<long>(s.encoded.tokens.size()) + 2;
        if (config_.reference) c += static_cast<long>(s.reference.tokens.size()) + 2;
        if (!batch.empty() && cost + c > config_.tokens_per_batch && !emit(k)) return;
        cost += c;
      }
      if (ok) batch.push_back(std::move(s));
      const bool slot_full = !by_tokens && ((k + 1) % config_.batch_size == 0 || k + 1 == n);
      if ((slot_full || (by_tokens && k + 1 == n && !batch.empty())) && !emit(k + 1)) return;
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = e.what();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = true;
  cv_.notify_all();
}

bool Loader::next(std::vector<Sample>* batch) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return !queue_.empty() || finished_; });
  MESHLM_CHECK(error_.empty(), reader_->path() << ": loader failed: " << error_);
  if (queue_.empty()) return false;
  position_ = queue_.front().first;
  *batch = std::move(queue_.front().second);
  queue_.pop_front();
  cv_.notify_all();
  return true;
}

long Loader::position() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return position_;
}

}  // namespace meshlm
