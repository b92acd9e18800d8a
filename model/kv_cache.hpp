// The decoder's cache for generation: each layer's keys and values of the
// positions seen so far, in storage that grows by doubling (a step writes
// its position in place instead of concatenating, which copied the whole
// cache at every token). With bfloat16 storage (KVCache::bfloat16) a
// float32 model's keys and values are rounded as they are stored: a decode
// step at batch 16 reads its cache more than its weights, and this halves
// those bytes. Rows that share a prefix (a shape's candidates) can keep it
// once (share_rows): the decode step then reads it once for all of them.
#pragma once

#include <torch/torch.h>

#include <utility>
#include <vector>

namespace meshlm {

class LayerCache {
 public:
  // Appends k and v (B, H, T, D); returns views (B, H, length, D) of every
  // position so far, in the storage's type for one position (the decode
  // step reads them there) and in k's type for several. Rows sharing a
  // prefix get it gathered into a copy of their own.
  std::pair<torch::Tensor, torch::Tensor> append(const torch::Tensor& k, const torch::Tensor& v);
  // Appends without returning anything (a prefill's last layer, a decode
  // step of rows sharing a prefix).
  void store(const torch::Tensor& k, const torch::Tensor& v);
  // Before the first append: store in bfloat16.
  void set_bfloat16(bool on) { bfloat16_ = on; }
  // Keeps only the batch rows `rows` (int64 indices), in that order.
  void keep_rows(const torch::Tensor& rows);
  // Row b's positions so far become those of stored row copy_of[b] (int64
  // indices), kept once however many rows take them; later positions are
  // each row's own. Once per cache, right after the prefill.
  void share_rows(const torch::Tensor& copy_of);
  int64_t length() const { return (shares_rows() ? shared_keys_.size(2) : 0) + length_; }
  // Views (B, H, length, D) of every position so far in the storage's type
  // (with a shared prefix, gathered into each row's copy).
  std::pair<torch::Tensor, torch::Tensor> positions() const;

  // Where rows share a prefix: the prefixes (P, H, S, D), each row's prefix
  // (B, int64), and the rows' own positions after it (B, H, T, D).
  bool shares_rows() const { return shared_keys_.defined(); }
  const torch::Tensor& shared_keys() const { return shared_keys_; }
  const torch::Tensor& shared_values() const { return shared_values_; }
  const torch::Tensor& shared_of() const { return shared_of_; }
  torch::Tensor own_keys() const;
  torch::Tensor own_values() const;

 private:
  torch::Tensor keys_, values_;  // (B, H, capacity, D)
  int64_t length_ = 0;
  torch::Tensor shared_keys_, shared_values_, shared_of_;
  bool bfloat16_ = false;
};

// Every layer's cache; all rows of a batch share one length (generation
// starts them together and drops finished ones).
struct KVCache {
  std::vector<LayerCache> layers;
  // Store keys and values in bfloat16 whatever the model computes in.
  bool bfloat16 = false;
  // Cached rows before the first position id of the decoded tokens minus
  // that id: 0, or an aligned reference's length (model.reference_aligned).
  int64_t position_shift = 0;
  int64_t length() const { return layers.empty() ? 0 : layers[0].length(); }
  void keep_rows(const torch::Tensor& rows) {
    for (LayerCache& l : layers) l.keep_rows(rows);
  }
  void share_rows(const torch::Tensor& copy_of) {
    for (LayerCache& l : layers) l.share_rows(copy_of);
  }
};

}  // namespace meshlm
