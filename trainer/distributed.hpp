// Data parallelism across processes and machines with LibTorch's c10d:
// ProcessGroupGloo over a TCPStore, configured from the variables torchrun
// sets (RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR,
// MASTER_PORT). With WORLD_SIZE unset or 1 every call is a cheap no-op.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

namespace c10d {
class Work;
}

namespace meshlm {

struct DistributedEnv {
  int rank = 0, world_size = 1, local_rank = 0, local_world_size = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;

  // Reads the torchrun variables; throws Error naming a malformed one.
  static DistributedEnv from_environment();
};

class Distributed {
 public:
  // `timeout_s`: how long a collective (and joining the group) waits for the
  // other ranks before it fails naming them.
  explicit Distributed(const DistributedEnv& env, int timeout_s = 300);
  ~Distributed();
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;

  int rank() const { return env_.rank; }
  int world_size() const { return env_.world_size; }

  // Sums every parameter's gradient over the ranks, in buckets of about
  // `bucket_mb` (a parameter without a gradient contributes zeros).
  void all_reduce_gradients(const std::vector<torch::Tensor>& params, double bucket_mb = 16.0);
  // Element-wise sums of a few numbers over the ranks (token counts, losses, flags).
  std::vector<double> all_reduce_sum(const std::vector<double>& values);
  // Rank 0's parameter values on every rank.
  void broadcast_parameters(const std::vector<torch::Tensor>& params);
  // Rank 0's string on every rank (e.g. the checkpoint to resume from).
  std::string broadcast_string(const std::string& value);
  void barrier();

 private:
  struct Group;
  // Waits for a collective; its failure becomes an Error naming this rank.
  void finish(const c10::intrusive_ptr<c10d::Work>& work, const char* what) const;
  DistributedEnv env_;
  int timeout_s_;
  std::unique_ptr<Group> group_;
};

}  // namespace meshlm
