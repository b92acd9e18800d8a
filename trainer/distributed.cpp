#include "trainer/distributed.hpp"

// USE_C10D_GLOO comes with LibTorch's CMake flags.
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <csignal>
#include <cstdlib>

#include "core/error.hpp"

namespace meshlm {

namespace {

int int_from_env(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  MESHLM_CHECK(end && *end == '\0' && x >= 0, "environment variable " << name << "='" << v << "' is not a non-negative integer");
  return static_cast<int>(x);
}

// The network device Gloo binds: GLOO_SOCKET_IFNAME names an interface (as
// in PyTorch); a loopback master means one machine; else this machine's
// hostname (which must not resolve to loopback when machines are several).
std::shared_ptr<::gloo::transport::Device> gloo_device(const std::string& master_addr) {
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  if (master_addr == "localhost" || master_addr.rfind("127.", 0) == 0)
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

DistributedEnv DistributedEnv::from_environment() {
  DistributedEnv e;
  e.world_size = int_from_env("WORLD_SIZE", 1);
  e.rank = int_from_env("RANK", 0);
  e.local_rank = int_from_env("LOCAL_RANK", e.rank);
  e.local_world_size = int_from_env("LOCAL_WORLD_SIZE", e.world_size);
  e.master_port = int_from_env("MASTER_PORT", 29500);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) e.master_addr = a;
  MESHLM_CHECK(e.world_size >= 1, "WORLD_SIZE must be at least 1");
  MESHLM_CHECK(e.rank < e.world_size, "RANK=" << e.rank << " is not below WORLD_SIZE=" << e.world_size);
  MESHLM_CHECK(e.master_port > 0 && e.master_port < 65536, "MASTER_PORT=" << e.master_port << " is not a port");
  return e;
}

struct Distributed::Group {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
  long broadcasts = 0;
};

Distributed::Distributed(const DistributedEnv& env, int timeout_s) : env_(env), timeout_s_(timeout_s) {
  if (env_.world_size <= 1) return;
  // A peer that dies leaves its sockets closed; the next write to one would
  // raise SIGPIPE and end this process without a word (status 141). Python
  // ignores SIGPIPE, which is why PyTorch's ranks report the broken
  // collective instead; ignoring it here turns the write into an error that
  // the collective's handler names.
  std::signal(SIGPIPE, SIG_IGN);
  group_ = std::make_unique<Group>();
  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(env_.master_port);
  so.isServer = env_.rank == 0;
  so.numWorkers = static_cast<std::size_t>(env_.world_size);
  so.timeout = std::chrono::seconds(timeout_s_);
  try {
    group_->store = c10::make_intrusive<c10d::TCPStore>(env_.master_addr, so);
    auto options = c10d::ProcessGroupGloo::Options::create(std::chrono::seconds(timeout_s_));
    options->devices.push_back(gloo_device(env_.master_addr));
    options->threads = 2;
    group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, env_.rank, env_.world_size, options);
  } catch (const std::exception& e) {
    MESHLM_FAIL("rank " << env_.rank << " of " << env_.world_size << ": cannot join the process group at "
                        << env_.master_addr << ":" << env_.master_port << ": " << e.what());
  }
}

Distributed::~Distributed() = default;

// A peer that died or a network that broke surfaces here first: say so with
// this rank's place in the group.
void Distributed::finish(const c10::intrusive_ptr<c10d::Work>& work, const char* what) const {
  try {
    work->wait();
  } catch (const std::exception& e) {
    // Gloo says "Timed out" when a peer is silent (stopped, hung, its
    // network gone) rather than gone; with two ranks the peer is the other.
    const std::string message = e.what();
    const bool timed_out = message.find("imed out") != std::string::npos;
    std::string peer = "another rank";
    if (env_.world_size == 2) peer = "rank " + std::to_string(1 - env_.rank);
    if (timed_out)
      MESHLM_FAIL("rank " << env_.rank << " of " << env_.world_size << ": " << what << " timed out after "
                          << timeout_s_ << " s (distributed.timeout_s) waiting for " << peer
                          << " (stopped, hung, or its network went silent): " << message);
    MESHLM_FAIL("rank " << env_.rank << " of " << env_.world_size << ": " << what << " failed (" << peer
                        << " stopped, or the network broke): " << message);
  }
}

void Distributed::all_reduce_gradients(const std::vector<torch::Tensor>& params, double bucket_mb) {
  if (!group_) return;
  torch::NoGradGuard no_grad;
  const int64_t bucket_elements = static_cast<int64_t>(bucket_mb * 1024 * 1024 / sizeof(float));
  std::vector<torch::Tensor> grads;
  for (const auto& p : params) {
    if (!p.grad().defined()) const_cast<torch::Tensor&>(p).mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  std::size_t start = 0;
  while (start < grads.size()) {
    std::size_t end = start;
    int64_t elements = 0;
    while (end < grads.size() && (end == start || elements + grads[end].numel() <= bucket_elements)) elements += grads[end++].numel();
    std::vector<torch::Tensor> flat_parts;
    for (std::size_t i = start; i < end; ++i) flat_parts.push_back(grads[i].reshape({-1}));
    std::vector<torch::Tensor> bucket{torch::cat(flat_parts)};
    finish(group_->pg->allreduce(bucket), "gradient all-reduce");
    int64_t offset = 0;
    for (std::size_t i = start; i < end; ++i) {
      const int64_t n = grads[i].numel();
      grads[i].copy_(bucket[0].narrow(0, offset, n).view_as(grads[i]));
      offset += n;
    }
    start = end;
  }
}

std::vector<double> Distributed::all_reduce_sum(const std::vector<double>& values) {
  if (!group_) return values;
  std::vector<torch::Tensor> t{torch::tensor(values, torch::kFloat64)};
  finish(group_->pg->allreduce(t), "all-reduce");
  std::vector<double> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = t[0][static_cast<int64_t>(i)].item<double>();
  return out;
}

void Distributed::broadcast_parameters(const std::vector<torch::Tensor>& params) {
  if (!group_) return;
  torch::NoGradGuard no_grad;
  for (const auto& p : params) {
    std::vector<torch::Tensor> t{p.detach()};
    finish(group_->pg->broadcast(t), "parameter broadcast");
  }
}

std::string Distributed::broadcast_string(const std::string& value) {
  if (!group_) return value;
  const std::string key = "meshlm/broadcast/" + std::to_string(group_->broadcasts++);
  if (env_.rank == 0) {
    group_->store->set(key, std::vector<uint8_t>(value.begin(), value.end()));
    return value;
  }
  const std::vector<uint8_t> bytes = group_->store->get(key);
  return std::string(bytes.begin(), bytes.end());
}

void Distributed::barrier() {
  if (!group_) return;
  finish(group_->pg->barrier(), "barrier");
}

}  // namespace meshlm
