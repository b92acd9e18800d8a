// Generation throughput against batch size: generated tokens/s of
// meshlm::generate (KV cache, grammar mask, top-k/top-p sampling, as eval
// runs it) on random weights, every row decoding `tokens` tokens, beside the
// roofline of a decode step: the bytes it must read (weights once per step,
// each row's keys and values) at the memory bandwidth measured in the same
// run, and its FLOPs at the rate its path's products run at, measured in the
// same run (ATen's, or the packed layer's), plus the prefill's share of a
// step as measured (it is compute, and with distinct clouds it grows with
// the batch); from it, the ceiling of batch b / batch 1; the CPU's
// FMA peak (bench/machine_peak.hpp) heads the output, and each step's
// model arithmetic is printed as a share of it. Each batch runs with ATen's
// float32 products (BLAS packs the weights at every call) and with weights
// packed once (model/packed_linear.hpp; packed before the clock starts, as
// eval's MeshGenerator packs them once per load), and with the KV cache in float32 or
// bfloat16 as asked, alternating round by round, and prints the ratios.
// `--weights bf16` adds generate's --bf16 on a CPU with bfloat16 units:
// weights packed once as bfloat16, the cache in bfloat16 ("bf16");
// `--weights autocast` its path elsewhere, ATen's products under autocast.
//
//   build/bench/bench_generation [--model tiny|opt-125m] [--tokens N] [--batches 1,4,16] [--rounds R]
//                                [--weights both|aten|packed|bf16|autocast or a list: packed,bf16]   (one path alone: for a profiler)
//                                [--kv float32|bfloat16|both]   (the KV cache's storage, SamplingOptions::kv_bfloat16)
//                                [--same-cloud 1]   (every row one cloud, as a shape's candidates: one prefill)
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>

#include "bench/machine_peak.hpp"
#include "core/heap_policy.hpp"
#include "core/statistics.hpp"
#include "model/attention.hpp"
#include "model/decode_attention.hpp"
#include "model/autocast.hpp"
#include "model/generator.hpp"
#include "model/packed_linear.hpp"

using namespace meshlm;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Read bandwidth: summing a tensor far larger than the caches.
double read_gbytes_per_s() {
  const torch::Tensor big = torch::ones({64 * 1024 * 1024});  // 256 MB
  big.sum();
  std::vector<double> rates;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    big.sum().item<float>();
    rates.push_back(static_cast<double>(big.numel()) * 4 / seconds_since(t0) / 1e9);
  }
  return median(rates);
}

// The product's rate at m rows of a k -> n layer: ATen's (BLAS, W repacked
// per call) or, with `packed`, on W packed once (model/packed_linear.hpp),
// so that each path's roofline takes the rate its own layers run at.
double gemm_gflops(int m, int k, int n, bool packed, torch::ScalarType type) {
  const torch::Tensor a = torch::randn({m, k}), w = torch::randn({n, k});
  const auto layer = packed ? std::make_unique<PackedLinear>(w, torch::Tensor(), type) : nullptr;
  const auto run = [&] { return layer ? layer->forward(a) : torch::mm(a, w.t()); };
  run();
  int reps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < 0.5 || reps < 3) {
    run();
    ++reps;
  }
  return 2.0 * m * k * n * reps / seconds_since(t0) / 1e9;
}

// The model alone: start + `tokens` cached steps at batch b, no mask, no
// sampling. Returns ms per step, start included, and the start's (the
// prefix's prefill) share of it.
struct RawStep {
  double ms, prefill_ms;
};
RawStep raw_step_ms(MeshLM& model, const torch::Tensor& prefix, int tokens, bool packed, bool kv_bfloat16,
                    torch::ScalarType type, bool autocast, bool same_cloud) {
  PackedWeightsScope scope(*model->transformer, packed, type);
  AutocastScope bfloat16(autocast);
  const int64_t b = prefix.size(0);
  const torch::Tensor tok = torch::full({b}, 10, torch::kLong), role = torch::full({b}, 7, torch::kLong);
  KVCache cache;
  cache.bfloat16 = kv_bfloat16;
  const auto t0 = Clock::now();
  if (same_cloud) {  // as generate: one prefill, kept once for every row
    model->prefill(prefix.narrow(0, 0, 1), &cache);
    cache.share_rows(torch::zeros({b}, torch::kLong));
  } else {
    model->prefill(prefix, &cache);
  }
  const double prefill = seconds_since(t0);
  for (int i = 0; i < tokens; ++i) model->step(tok, role, &cache);
  return {seconds_since(t0) / tokens * 1e3, prefill / tokens * 1e3};
}

// Microseconds to draw one token for each of `rows` rows of a vocab-wide
// distribution: sample_rows (generate's way) against one
// torch::multinomial per row (its way before), alternating, medians of 5.
std::pair<double, double> sampling_us(int64_t rows, int64_t vocab) {
  const torch::Tensor probs = torch::rand({rows, vocab}).softmax(-1);
  std::vector<torch::Generator> gens;
  std::vector<torch::Generator*> pointers;
  for (int64_t a = 0; a < rows; ++a) gens.push_back(at::detail::createCPUGenerator(static_cast<uint64_t>(a)));
  for (auto& g : gens) pointers.push_back(&g);
  std::vector<double> batched, per_row;
  const int reps = 200;
  for (int round = 0; round < 5; ++round) {
    auto t0 = Clock::now();
    for (int r = 0; r < reps; ++r) sample_rows(probs, pointers);
    batched.push_back(seconds_since(t0) / reps * 1e6);
    t0 = Clock::now();
    for (int r = 0; r < reps; ++r) {
      torch::Tensor next = torch::empty({rows}, torch::kLong);
      for (int64_t a = 0; a < rows; ++a) next[a] = torch::multinomial(probs[a], 1, false, gens[a]).item<int64_t>();
    }
    per_row.push_back(seconds_since(t0) / reps * 1e6);
  }
  return {median(batched), median(per_row)};
}

// Every decoder linear packed, each with a random input of `rows` rows, in
// layer order: 340 MB of weights for opt-125m, so no layer's weights are
// still in cache when its turn comes, as in a step.
struct DecoderProducts {
  std::vector<std::shared_ptr<const PackedLinear>> linears;
  std::vector<torch::Tensor> inputs;
  DecoderProducts(MeshLM& model, int64_t rows, torch::ScalarType type) {
    for (const auto& m : model->transformer->model->decoder->modules(false))
      if (const auto* l = m->as<torch::nn::LinearImpl>()) {
        linears.push_back(std::make_shared<const PackedLinear>(l->weight, l->bias, type));
        inputs.push_back(torch::randn({rows, l->weight.size(1)}));
      }
  }
  double run_ms() const {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < linears.size(); ++i) linears[i]->forward(inputs[i]);
    return seconds_since(t0) * 1e3;
  }
};

// The model step's two big parts alone at batch b, each over its own
// memory: the decoder's products (DecoderProducts) and the decode
// attention over `prefix` + `own` cached positions of every layer, in
// float32 or bfloat16; with `shared`, the prefix is one for all rows, kept
// once (as a shape's candidates keep it). Returns ms per step: {products, attention}.
std::pair<double, double> step_parts_ms(MeshLM& model, int64_t b, int64_t prefix, int64_t own, bool shared,
                                        bool kv_bfloat16, torch::ScalarType weights) {
  const DecoderProducts products(model, b, weights);
  const ModelConfig& c = model->config();
  const int64_t heads = c.decoder.heads, d = c.decoder.hidden / heads;
  std::vector<torch::Tensor> ks, vs, pks, pvs;
  const auto type = kv_bfloat16 ? torch::kBFloat16 : torch::kFloat32;
  for (int l = 0; l < c.decoder.layers; ++l) {
    const int64_t rows = shared ? 1 : b;
    pks.push_back(torch::randn({rows, heads, prefix, d}).to(type));
    pvs.push_back(torch::randn({rows, heads, prefix, d}).to(type));
    ks.push_back(torch::randn({b, heads, own, d}).to(type));
    vs.push_back(torch::randn({b, heads, own, d}).to(type));
    if (!shared) {  // each row's prefix and own positions as one run
      ks.back() = torch::cat({pks.back(), ks.back()}, 2);
      vs.back() = torch::cat({pvs.back(), vs.back()}, 2);
    }
  }
  const torch::Tensor q = torch::randn({b, heads, 1, d});
  const torch::Tensor prefix_of = torch::zeros({b}, torch::kLong);
  AttentionOptions causal;
  causal.causal = true;  // one query: it sees every key
  std::vector<double> product_ms, attention_ms;
  for (int r = 0; r < 7; ++r) {
    product_ms.push_back(products.run_ms());
    const auto t0 = Clock::now();
    for (int l = 0; l < c.decoder.layers; ++l) {
      if (shared)
        decode_attention_shared(q, pks[l], pvs[l], prefix_of, ks[l], vs[l]);
      else
        meshlm::attention(q, ks[l], vs[l], causal);
    }
    attention_ms.push_back(seconds_since(t0) * 1e3);
  }
  return {median(product_ms), median(attention_ms)};
}

// The prefill's products alone: DecoderProducts on `rows` rows (batch x
// prefix positions). Returns ms, a median of 3.
double prefill_products_ms(MeshLM& model, int64_t rows, torch::ScalarType type) {
  const DecoderProducts products(model, rows, type);
  std::vector<double> times;
  for (int r = 0; r < 3; ++r) times.push_back(products.run_ms());
  return median(times);
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(std::atoi(item.c_str()));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("heap: %s\n", meshlm::keep_freed_memory_in_heap() ? "freed memory kept (core/heap_policy.hpp, as meshlm runs)"
                                                                 : "glibc's settings (the environment's)");
  std::string name = "tiny", weights = "both", kv = "float32";
  int tokens = 1024, rounds = 3, threads = static_cast<int>(std::thread::hardware_concurrency()), same_cloud = 0;
  std::vector<int> batches = {1, 4, 16};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--model") == 0) name = argv[i + 1];
    else if (std::strcmp(argv[i], "--tokens") == 0) tokens = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--batches") == 0) batches = parse_list(argv[i + 1]);
    else if (std::strcmp(argv[i], "--rounds") == 0) rounds = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--threads") == 0) threads = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--weights") == 0) weights = argv[i + 1];
    else if (std::strcmp(argv[i], "--kv") == 0) kv = argv[i + 1];
    else if (std::strcmp(argv[i], "--same-cloud") == 0) same_cloud = std::atoi(argv[i + 1]);
  }
  const std::vector<std::string> weight_paths =
      weights == "both" ? std::vector<std::string>{"aten", "packed"} : split_list(weights);
  const auto wants = [&](const char* w) { return std::find(weight_paths.begin(), weight_paths.end(), w) != weight_paths.end(); };
  for (const std::string& w : weight_paths)
    if (w != "aten" && w != "packed" && w != "bf16" && w != "autocast") {
      std::fprintf(stderr, "bench_generation: --weights both, aten, packed, bf16, autocast or a list of them, got '%s'\n",
                   weights.c_str());
      return 2;
    }
  if (kv != "both" && kv != "float32" && kv != "bfloat16") {
    std::fprintf(stderr, "bench_generation: --kv both, float32 or bfloat16, got '%s'\n", kv.c_str());
    return 2;
  }
  torch::set_num_threads(threads);
  torch::NoGradGuard no_grad;
  ModelConfig c = ModelConfig::from_file(std::string(MESHLM_SOURCE_DIR) + "/configs/model/" + name + ".yaml");
  c.max_faces = std::max(c.max_faces, static_cast<int>((tokens + 16) / (9 * c.max_seq_ratio)) + 1);
  torch::manual_seed(0);
  MeshLM model(c);
  model->eval();
  const auto tokenizer = make_tokenizer(c.tokenizer, c.tokenizer_options());

  const double bandwidth = read_gbytes_per_s();
  int64_t weight_bytes = 0, params = 0;
  for (const auto& p : model->transformer->parameters()) {
    weight_bytes += p.numel() * 4;
    params += p.numel();
  }
  const int64_t embedding = model->transformer->model->decoder->named_parameters()["embed_tokens.weight"].numel() +
                            model->transformer->model->decoder->named_parameters()["embed_positions.weight"].numel();
  const double d = c.decoder.hidden, layers = c.decoder.layers, prefix = c.prefix_length();
  const double mean_length = prefix + tokens / 2.0;  // keys each step reads, on average
  std::printf("bench_generation: %s (decoder %lld parameters, %.0f MB), %d tokens per row after a %d-position prefix, "
              "%d threads, OPENBLAS_CORETYPE=%s\n",
              name.c_str(), static_cast<long long>(params), weight_bytes / 1e6, tokens, c.prefix_length(),
              torch::get_num_threads(), std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "(unset)");
  if (same_cloud) std::printf("every row of a batch one cloud (--same-cloud): one prefill per batch, as a shape's candidates\n");
  const bench::MachinePeak peak = bench::measure_machine_peak(torch::get_num_threads());
  std::printf("%s", bench::describe(peak).c_str());
  std::printf("read bandwidth %.1f GB/s (sum of 256 MB)\n", bandwidth);
  std::printf("packed kernel at batch 16: %s\n", [&] {
    const PackedLinear probe(model->transformer->lm_head->weight, torch::Tensor());
    const std::string k = probe.kernel(16);
    return k.empty() ? std::string("none (torch::linear)") : k;
  }().c_str());
  const bool bf16_weights = wants("bf16") && packed_bfloat16_available();
  if (wants("bf16"))
    std::printf("bfloat16 weights (--bf16): %s\n", bf16_weights ? [&] {
      return PackedLinear(model->transformer->lm_head->weight, torch::Tensor(), torch::kBFloat16).kernel(16);
    }().c_str() : "no bfloat16 units or kernel on this CPU: not measured");
  for (int b : batches) {
    const auto [batched, per_row] = sampling_us(b, model->vocab_size());
    std::printf("sampling %d rows: %.1f us a step (one multinomial per row: %.1f us)\n", b, batched, per_row);
  }
  for (const char* when : {"first", "again"}) {
    const auto t0 = Clock::now();
    PackedWeightsScope scope(*model->transformer, true);
    std::printf("packing every decoder weight (%s): %.1f ms\n", when, seconds_since(t0) * 1e3);
  }
  // Paths 0..7: bit 0 packed weights, bit 1 a bfloat16 KV cache, bit 2
  // --bf16: with bit 0 bfloat16 weights packed, without it autocast (both
  // with a bfloat16 cache).
  constexpr int kPaths = 8;
  auto path_on = [&](int path) {
    const bool packed = path & 1, narrow = path & 2;
    if (path & 4) return narrow && (packed ? bf16_weights : wants("autocast"));
    return wants(packed ? "packed" : "aten") && (kv == "both" || narrow == (kv == "bfloat16"));
  };
  auto path_name = [](int path) {
    if (path & 4) return std::string(path & 1 ? "bf16" : "autocast");
    return std::string(path & 1 ? "packed" : "aten") + (path & 2 ? "+kv16" : "");
  };
  auto path_type = [](int path) { return path & 4 ? torch::kBFloat16 : torch::kFloat32; };
  std::printf("%6s %12s %12s %9s %12s %12s %12s %12s %10s %8s\n", "batch", "path", "tokens/s", "x batch1", "ms/step",
              "model ms", "roofline ms", "GEMM GF/s", "bytes/step", "of peak");
  // Every batch's prefix first, then the rounds with the batches taking
  // turns inside each, so that batch b and the first batch are measured
  // minutes apart at most: this machine's memory bandwidth drifted by a
  // third from one minute to the next (AMD EPYC, 2026-12-25), and measured
  // one after the other their ratio moved with it.
  struct Batch {
    int b;
    torch::Tensor prefix;
    std::vector<double> rates[kPaths], raw[kPaths], prefill[kPaths];  // per round
  };
  std::vector<Batch> runs;
  for (int b : batches) {
    // One cloud: encoded once and its prefix repeated, as MeshGenerator
    // does for a shape's candidates (a batch of equal clouds does not encode
    // to equal rows bit for bit, and generate shares only equal rows).
    const int64_t encoded = same_cloud ? 1 : b;
    const torch::Tensor clouds = torch::rand({encoded, 256, 6}) - 0.5;
    model->encode_prefix(clouds);  // warm
    const auto encode_start = Clock::now();
    const torch::Tensor prefix_t = model->encode_prefix(clouds).expand({b, -1, -1}).contiguous();
    std::printf("%6d %12s encoding %lld clouds of 256 points: %.1f ms\n", b, "", static_cast<long long>(encoded),
                seconds_since(encode_start) * 1e3);
    runs.push_back({b, prefix_t, {}, {}, {}});
  }
  SamplingOptions opt;
  // No eos: every row decodes `tokens` tokens, so a batch is b x tokens.
  opt.max_tokens = opt.min_tokens = tokens;
  std::vector<double> bandwidths = {bandwidth};  // at the start and in each round: the rooflines take their median
  for (int r = 0; r < rounds; ++r) {
    bandwidths.push_back(read_gbytes_per_s());
    for (Batch& run : runs) {
      for (int path = 0; path < kPaths; ++path) {
        if (!path_on(path)) continue;
        opt.seed = static_cast<uint64_t>(r);
        opt.packed_weights = path & 1;
        opt.kv_bfloat16 = path & 2;
        opt.bfloat16 = path & 4;  // without bit 0: autocast
        // Packed as a loaded model is: generate's own scope then packs nothing.
        const PackedWeightsScope loaded(*model->transformer, path & 1, path_type(path));
        const auto t0 = Clock::now();
        const std::vector<Generated> out = generate(model, *tokenizer, run.prefix, opt);
        const double s = seconds_since(t0);
        long n = 0;
        for (const Generated& g : out) n += g.steps;
        run.rates[path].push_back(n / s);
        const RawStep step =
            raw_step_ms(model, run.prefix, tokens, path & 1, path & 2, path_type(path), path == 6, same_cloud);
        run.raw[path].push_back(step.ms);
        run.prefill[path].push_back(step.prefill_ms);
      }
    }
  }
  std::printf("read bandwidth at the start and in each round:");
  for (double g : bandwidths) std::printf(" %.1f", g);
  const double round_bandwidth = median(bandwidths);
  std::printf(" GB/s; the rooflines take their median, %.1f\n", round_bandwidth);
  double base_roofline[kPaths] = {};  // the first batch's, ms a step
  for (const Batch& run : runs) {
    const int b = run.b;
    const auto& rates = run.rates;
    const auto& raw = run.raw;
    const auto& prefill = run.prefill;
    const Batch& first = runs.front();
    const double flops = 2.0 * static_cast<double>(params - embedding) * b + 4.0 * b * mean_length * d * layers;
    // Bytes of the weights a step reads: every one but the embeddings' unused rows, once.
    const auto step_weight_bytes = [&](int path) { return static_cast<double>(weight_bytes - embedding * 4) * (path == 7 ? 0.5 : 1); };
    // Each row's keys and values of every layer, 4 or 2 bytes each; with one
    // cloud, the prefix's once.
    const double kv_positions = same_cloud ? prefix + b * tokens / 2.0 : b * mean_length;
    const auto step_kv_bytes = [&](int path) { return kv_positions * d * (path & 2 ? 2 : 4) * 2 * layers; };
    double gemm_rate[3] = {0, 0, 0};  // ATen's float32, packed float32, packed bfloat16: the same for either cache
    for (int path = 0; path < kPaths; ++path) {
      if (!path_on(path)) continue;
      const double bytes = step_weight_bytes(path) + step_kv_bytes(path);
      double& gemm = gemm_rate[path == 7 ? 2 : path & 1];  // autocast's roofline at ATen's float32 rate
      if (gemm == 0) gemm = gemm_gflops(b, c.decoder.hidden, c.decoder.ffn, path & 1, path_type(path));
      // The prefill is compute at its measured rate: counted as measured.
      const double roofline_ms =
          std::max(bytes / (round_bandwidth * 1e9), flops / (gemm * 1e9)) * 1e3 + median(prefill[path]);
      const double rate = median(rates[path]);
      std::vector<double> against_first;  // round by round: the batches ran side by side
      for (int r = 0; r < rounds; ++r) against_first.push_back(rates[path][r] / first.rates[path][r]);
      if (&run == &first) base_roofline[path] = roofline_ms;
      // The decoder step's arithmetic per second against the FMA peak of its products' type.
      const double step_gflops = flops / (median(raw[path]) * 1e-3) / 1e9;
      const double path_peak = path & 4 ? peak.bfloat16_all_cores : peak.float32_all_cores;
      std::printf("%6d %12s %12.1f %9.2f %12.2f %12.2f %12.2f %12.1f %9.0fM %7.1f%%\n", b, path_name(path).c_str(), rate,
                  median(against_first), b / rate * 1e3, median(raw[path]), roofline_ms, gemm, bytes / 1e6,
                  path_peak > 0 ? 100 * step_gflops / path_peak : 0.0);
      // How far batching can go here: the first batch's measured step, and
      // its roofline, against this roofline. Only the first is above the
      // second where the first batch runs slower than its own roofline.
      if (&run != &first) {
        const double first_ms = first.b / median(first.rates[path]) * 1e3;
        std::printf("%6d %12s ceiling of x batch%d: %.2fx (%d / %d x its measured %.2f ms a step / this roofline), "
                    "%.2fx (against its roofline, %.2f ms)\n",
                    b, "", first.b, b * first_ms / first.b / roofline_ms, b, first.b, first_ms,
                    b * base_roofline[path] / first.b / roofline_ms, base_roofline[path]);
      }
    }
    // The packed paths' steps split into their parts.
    bool prefill_printed[2] = {false, false};  // per weights type, once per batch
    for (int path : {1, 3, 7}) {
      if (!path_on(path)) continue;
      const bool narrow = path & 2;
      bool& printed = prefill_printed[path & 4 ? 1 : 0];
      if (!printed) {
        printed = true;
        const int64_t prefill_rows = same_cloud ? 1 : b;
        const double ms = prefill_products_ms(model, prefill_rows * c.prefix_length(), path_type(path));
        std::printf("%6d %12s prefill's products alone (%s weights) %.1f ms, %.1f GFLOP/s (the prefill: %.1f ms)\n", b, "",
                    path & 4 ? "bfloat16" : "float32", ms,
                    2.0 * static_cast<double>(params - embedding) * prefill_rows * c.prefix_length() / (ms * 1e6),
                    median(prefill[path]) * tokens);
      }
      const auto [products, attention_ms] = step_parts_ms(model, b, static_cast<int64_t>(prefix), tokens / 2, same_cloud, narrow, path_type(path));
      std::printf("%6d %12s model ms = prefill %.2f + products alone %.2f (%.1f GB/s of weights) + attention alone %.2f "
                  "(%.1f GB/s of %s cache) + the rest %.2f\n",
                  b, path_name(path).c_str(), median(prefill[path]), products, step_weight_bytes(path) / (products * 1e6),
                  attention_ms, step_kv_bytes(path) / (attention_ms * 1e6), narrow ? "bfloat16" : "float32",
                  median(raw[path]) - median(prefill[path]) - products - attention_ms);
    }
    // Each pair of paths that differ in one choice, as a median of the rounds' ratios.
    for (int from = 0; from < kPaths; ++from) {
      for (int bit : {1, 2, 4}) {
        const int to = from | bit;
        if (to == from || !path_on(from) || !path_on(to)) continue;
        std::vector<double> ratios;
        for (int r = 0; r < rounds; ++r) ratios.push_back(rates[to][r] / rates[from][r]);
        std::printf("%6d %12s %11.2fx (median of the rounds' %s / %s tokens/s; model step %.2fx)\n", b, "ratio",
                    median(ratios), path_name(to).c_str(), path_name(from).c_str(), median(raw[from]) / median(raw[to]));
      }
    }
  }
  std::printf("(medians of %d rounds, each running every batch in turn; x batch1: the median of the rounds' ratios to "
              "the first batch; ms/step = batch / tokens/s of generate; model ms: the decoder's cached step "
              "alone; roofline = max(bytes / bandwidth, FLOPs / the row's own GEMM rate at that batch: ATen's, or "
              "the packed layer's) + the prefill per step as measured (compute); ceiling: how far batch b / batch 1 "
              "can go against that roofline, from batch 1 as measured and from batch 1 at its own roofline; of peak: the model step's FLOPs per second against the FMA peak on all cores of its products' type)\n", rounds);
  return 0;
}
