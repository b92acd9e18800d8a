// Training samples from prepared datasets: the reference augmentation, then
// quantize, clean, sort and tokenize; batches assembled by a background
// thread. Deterministic for (seed, epoch, rank): every sample's randomness
// comes from its own generator seeded by those and its index.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/config_reader.hpp"
#include "core/reference_pick.hpp"
#include "data/dataset.hpp"
#include "data/reference_corruption.hpp"
#include "data/reference_neighbours.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

struct LoaderConfig {
  std::string tokenizer = "amt";
  TokenizerOptions tokenizer_options;  // bins, and bpt's and edgebreaker's knobs
  int batch_size = 1;
  // > 0: a batch is as many samples as fit this many positions (each costs
  // prefix_tokens + its tokens + bos and eos; at least one per batch), the
  // budget of a packed row; batch_size is then unused.
  long tokens_per_batch = 0;
  long prefix_tokens = 0;
  bool shuffle = true;
  bool augment = true;
  double scale_min = 0.75, scale_max = 1.25;  // per axis
  bool rotate = true;                           // about the vertical (y) axis
  double shift_scale = 0.1;
  // Each sample's stored points in a fresh order every epoch (seeded by
  // seed, epoch and index), so that the encoder's first train.points are
  // another random subset of the cloud each time, as the reference draws its
  // points with np.random.choice; off: always the stored first ones.
  bool resample_points = false;
  double max_seq_ratio = 0.70;                  // drop samples whose tokens / 9F reach it
  long max_tokens = 0;                          // drop longer samples (0: no limit); the model's positions
  int prefetch = 4;                             // batches made ahead
  std::uint64_t seed = 0;
  int rank = 0, world_size = 1;
  // Occupancy samples (pretraining): the cloud and the occupancy queries with
  // their labels, the mesh neither tokenized nor filtered. Set from
  // train.objective, not read from `loader:`.
  bool occupancy = false;
  // > 0: each sample takes this many of its stored queries, half uniform and
  // half near (a fresh seeded subset every epoch, as Michelangelo samples
  // its volume and near points); 0: all. Set from train.occupancy.queries.
  int occupancy_queries = 0;
  // model.reference (issue 41): every sample also carries a reference's
  // tokens: one of its rows' neighbours in `reference_table`, read from
  // `reference_data` (the training split; "" : the loader's own dataset) and
  // given the sample's augmentation; or, in a share of samples, a corrupted
  // copy of the sample's own mesh, so that the model learns to edit. A
  // neighbour that is not in reference_data is refused: references come
  // from the training split only.
  bool reference = false;
  std::string reference_data;
  ReferenceNeighbours reference_table;
  double reference_corrupt_share = 0.1;
  // "stretch": the neighbours are read fitted to each row's own cloud, from
  // the files `meshlm neighbours --retrieval-fit stretch` writes beside the
  // split (data/reference_neighbours.hpp), as eval shows them with
  // --retrieval-fit stretch (likewise "stretch-snap"); "none": as stored.
  // The trainer picks the files.
  std::string reference_fit = "none";
  ReferenceCorruption reference_corruption;  // how those copies are changed
  bool reference_draw = true;  // one of a row's neighbours drawn per sample; false: the nearest
  // Every reference is the sample's own mesh, unchanged, and no neighbours
  // file is read: `eval --reference self`, which asks whether the model
  // copies a reference at all. Not a setting.
  bool reference_is_target = false;

  // The settings of the `loader:` mapping (core/settings_table.hpp); the
  // others are derived from the model and train settings.
  template <typename Config, typename F>
  static void for_each_setting(Config& c, F&& f) {
    f("", "shuffle", c.shuffle, "a fresh seeded order every epoch");
    f("", "resample_points", c.resample_points, "another random subset of each stored cloud every epoch");
    f("", "max_seq_ratio", c.max_seq_ratio, "drop training samples whose tokens / 9F reach it");
    f("", "prefetch", c.prefetch, "batches made ahead");
    f("", "reference_corrupt_share", c.reference_corrupt_share,
      "model.reference: share of samples whose reference is a corrupted copy of the target");
    f("", "reference_fit", c.reference_fit,
      "model.reference: none, or stretch: neighbours stretched per axis to each mesh's cloud (meshlm neighbours --retrieval-fit)");
    f("reference_corruption", "drop_faces", c.reference_corruption.drop_faces, "share of the copy's faces dropped");
    f("reference_corruption", "jitter", c.reference_corruption.jitter, "std-dev of each copied vertex coordinate's noise");
    f("reference_corruption", "max_degrees", c.reference_corruption.max_degrees, "largest rotation of the copy about the vertical axis");
    f("reference_corruption", "max_shift", c.reference_corruption.max_shift, "largest shift of the copy per axis");
    f("reference_corruption", "max_scale", c.reference_corruption.max_scale,
      "largest stretch of the copy per axis, as a share (0.25: factors 0.8..1.25)");
    f("augment", "enabled", c.augment, "random scale, rotation and shift of each training sample");
    f("augment", "scale_min", c.scale_min, "smallest scale per axis");
    f("augment", "scale_max", c.scale_max, "largest scale per axis");
    f("augment", "rotate", c.rotate, "a random rotation about the vertical axis");
    f("augment", "shift_scale", c.shift_scale, "largest shift per axis (the normalized mesh spans 1)");
  }

  // The same without augmentation, point resampling or shuffling: how
  // validation and evaluation read a split.
  LoaderConfig for_scoring() const {
    LoaderConfig c = *this;
    c.augment = c.resample_points = c.shuffle = c.reference_draw = false;
    c.reference_corrupt_share = 0;
    return c;
  }

  static LoaderConfig read(ConfigReader section);
  void validate() const;
};

struct Sample {
  std::string uid;
  Encoded encoded;   // raw tokenizer tokens and roles
  PointCloud points; // augmented with the mesh, normalized for the encoder
  int faces = 0;     // after quantization and cleaning
  // With LoaderConfig::occupancy: the queries moved with the cloud (the same
  // augmentation, then the cloud's encoder frame), uniform ones first.
  QueryPoints queries;
  std::vector<std::uint8_t> labels;
  int uniform_queries = 0;
  // With LoaderConfig::reference: the reference's tokens (empty when it did
  // not fit the positions or had no faces left), which mesh it is, and
  // whether it is a corrupted copy of this sample's own mesh.
  Encoded reference;
  std::string reference_uid;
  bool reference_is_copy = false;
};

struct LoaderStats {
  long samples = 0, dropped = 0;  // dropped: token ratio reached max_seq_ratio, or nothing left
  long empty_references = 0;      // references left empty: too long for the positions, or no faces
};

class Loader {
 public:
  Loader(const std::string& dataset, const LoaderConfig& config);
  ~Loader();

  // Starts producing `epoch`'s batches (this rank's share, in a seeded
  // order) from its `skip_samples`-th sample.
  void start_epoch(int epoch, long skip_samples = 0);
  // The next batch, or false at the end of the epoch. Batches whose samples
  // were all dropped are passed over (with one rank).
  bool next(std::vector<Sample>* batch);
  // Samples of the epoch consumed so far, dropped ones included: where
  // start_epoch(epoch, position()) continues exactly.
  long position() const;
  // Samples of an epoch this rank takes, before any is dropped.
  long samples_per_epoch() const { return samples_per_rank(); }
  LoaderStats stats() const;

  // One sample, as the background thread makes it (for tests and tools).
  bool make_sample(long index, int epoch, Sample* out) const;

 private:
  // Samples of an epoch this rank takes: with several ranks the tail that not
  // every rank would get is left out, so that all step together.
  long samples_per_rank() const;
  // Which stored occupancy queries a sample takes (uniform rows first).
  std::vector<Eigen::Index> query_rows(int uniform, int total, long index, int epoch) const;
  void stop();
  void produce(int epoch, long skip);
  // Resolves every record's neighbours to indices into the reference data.
  void index_references();
  // The reference of sample `index`, given its augmentation (linear, shift).
  void make_reference(long index, int epoch, const Mesh& own, const Eigen::Matrix3d& linear, const Eigen::Vector3d& shift,
                      Sample* out) const;

  LoaderConfig config_;
  std::unique_ptr<DatasetReader> reader_;
  std::unique_ptr<DatasetReader> reference_reader_;       // null: the references are in reader_
  std::vector<std::vector<long>> reference_indices_;       // per record, its neighbours, nearest first
  std::unique_ptr<Tokenizer> tokenizer_;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<long, std::vector<Sample>>> queue_;  // (position after it, batch)
  long position_ = 0;
  bool finished_ = true, stopping_ = false;
  std::string error_;
  LoaderStats stats_;
};

}  // namespace meshlm
