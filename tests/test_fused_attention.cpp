// The fused attention kernel against the plain matmul + softmax reference,
// forward and gradients, computed in float64 as the yardstick.
#include <catch2/catch.hpp>

#include <algorithm>
#include <torch/torch.h>

#include "model/attention.hpp"
#include "model/fused_attention.hpp"
#include "model/packed_linear.hpp"
#include "model/tile_product.hpp"

using namespace meshlm;

namespace {

struct Case {
  int64_t batch, heads, tq, tk, d;
  bool causal, padded;
};

struct Result {
  torch::Tensor out, dq, dk, dv;
};

// Random left-aligned padding: each batch row keeps its first n keys.
torch::Tensor random_key_mask(int64_t batch, int64_t tk) {
  torch::Tensor lengths = torch::randint(1, tk + 1, {batch, 1});
  return torch::arange(tk).unsqueeze(0) < lengths;
}

Result run(bool fused, const torch::Tensor& q0, const torch::Tensor& k0, const torch::Tensor& v0,
           const torch::Tensor& mask, const torch::Tensor& grad, torch::ScalarType type, bool causal) {
  // Fresh leaves per run (to() of the same type would alias the inputs).
  auto leaf = [&](const torch::Tensor& t) { return t.detach().clone().to(type).requires_grad_(); };
  torch::Tensor q = leaf(q0), k = leaf(k0), v = leaf(v0);
  torch::Tensor out = fused ? fused_attention(q, k, v, causal, mask)
                            : reference_attention(q, k, v, AttentionOptions{causal, mask, {}});
  (out * grad.to(type)).sum().backward();
  auto d = [](const torch::Tensor& t) {
    REQUIRE(t.defined());
    return t.detach().clone().to(torch::kFloat64);
  };
  return {d(out.detach()), d(q.grad()), d(k.grad()), d(v.grad())};
}

double relative_error(const torch::Tensor& a, const torch::Tensor& b) {
  const double scale = b.abs().max().item<double>();
  // Relative to the largest reference value, absolute below 1: with one
  // visible key the exact q and k gradients are 0 and only rounding remains.
  return (a - b).abs().max().item<double>() / std::max(scale, 1.0);
}

void check_case(const Case& c, torch::ScalarType type, double tolerance) {
  CAPTURE(c.batch, c.heads, c.tq, c.tk, c.d, c.causal, c.padded, type);
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  torch::Tensor q = torch::randn({c.batch, c.heads, c.tq, c.d}, f64) * 0.5;
  torch::Tensor k = torch::randn({c.batch, c.heads, c.tk, c.d}, f64) * 0.5;
  torch::Tensor v = torch::randn({c.batch, c.heads, c.tk, c.d}, f64);
  torch::Tensor grad = torch::randn({c.batch, c.heads, c.tq, c.d}, f64);
  torch::Tensor mask = c.padded ? random_key_mask(c.batch, c.tk) : torch::Tensor();
  const Result want = run(false, q, k, v, mask, grad, torch::kFloat64, c.causal);
  const Result got = run(true, q, k, v, mask, grad, type, c.causal);
  CHECK(relative_error(got.out, want.out) < tolerance);
  CHECK(relative_error(got.dq, want.dq) < tolerance);
  CHECK(relative_error(got.dk, want.dk) < tolerance);
  CHECK(relative_error(got.dv, want.dv) < tolerance);
}

std::vector<Case> shapes() {
  std::vector<Case> cases;
  for (int64_t t : {1, 2, 7, 127, 128, 129, 300, 1000}) {
    cases.push_back({1, 2, t, t, 16, true, false});
    cases.push_back({3, 2, t, t, 8, true, true});
  }
  cases.push_back({2, 3, 257, 257, 64, false, true});   // not causal
  cases.push_back({2, 2, 1, 333, 32, true, true});       // one decode step after a cache
  cases.push_back({1, 2, 50, 461, 32, true, false});     // a chunk after a cache
  cases.push_back({1, 1, 3000, 3000, 16, true, true});   // long
  return cases;
}

}  // namespace

TEST_CASE("fused attention equals the reference in float64", "[attention]") {
  torch::manual_seed(1);
  for (const Case& c : shapes()) check_case(c, torch::kFloat64, 1e-10);
}

TEST_CASE("fused attention in float32 is within 1e-5 of the float64 reference", "[attention]") {
  torch::manual_seed(2);
  for (const Case& c : shapes()) check_case(c, torch::kFloat32, 1e-5);
}

TEST_CASE("fused attention in bfloat16 is within bfloat16 tolerance", "[attention]") {
  torch::manual_seed(3);
  // bfloat16 keeps 8 bits of mantissa (relative step 2^-8 = 0.004); scores,
  // probabilities and products each round once or twice.
  for (const Case& c : {Case{2, 2, 300, 300, 32, true, true}, Case{1, 2, 1, 129, 64, true, false}})
    check_case(c, torch::kBFloat16, 3e-2);
}

TEST_CASE("fused attention gives zeros to a query that sees no key", "[attention]") {
  const torch::Tensor q = torch::randn({1, 1, 4, 8}), k = torch::randn({1, 1, 4, 8}), v = torch::randn({1, 1, 4, 8});
  torch::Tensor mask = torch::zeros({1, 4}, torch::kBool);
  mask.index_put_({0, 2}, true);  // only key 2: queries 0 and 1 see nothing under causality
  const torch::Tensor out = fused_attention(q, k, v, true, mask);
  CHECK(out.index({0, 0, 0}).abs().max().item<float>() == 0.0f);
  CHECK(out.index({0, 0, 1}).abs().max().item<float>() == 0.0f);
  CHECK(torch::allclose(out.index({0, 0, 3}), v.index({0, 0, 2}), 1e-6, 1e-6));
  CHECK(torch::isfinite(out).all().item<bool>());
}

TEST_CASE("fused attention refuses mismatched shapes", "[attention]") {
  const torch::Tensor q = torch::randn({1, 2, 4, 8}), k = torch::randn({1, 2, 5, 8});
  CHECK_THROWS_WITH(fused_attention(q, k, k, true, torch::ones({1, 4}, torch::kBool)), Catch::Contains("key_mask"));
  CHECK_THROWS_WITH(fused_attention(q, torch::randn({1, 2, 5, 4}), k, true, {}), Catch::Contains("do not match"));
}

#include "model/decode_attention.hpp"

namespace {

// One query per (batch, head) on a cache of `type` whose storage holds more
// positions than are filled, as LayerCache's does: the decode kernel and
// attention() (what the model's step calls) against float64 attention over
// the stored values (float and bfloat16 widen to double exactly), and
// several queries (a prefill), which take the other paths.
void check_decode_on_cache(int64_t t, int64_t d, torch::ScalarType type) {
  INFO("keys " << t << ", head width " << d << ", cache " << type);
  const torch::Tensor storage_k = torch::randn({3, 4, t + 50, d}).to(type);
  const torch::Tensor storage_v = torch::randn({3, 4, t + 50, d}).to(type);
  const torch::Tensor k = storage_k.narrow(2, 0, t), v = storage_v.narrow(2, 0, t);
  const torch::Tensor q = torch::randn({3, 4, 1, d}) * 2.0;
  torch::NoGradGuard no_grad;
  REQUIRE(decode_attention_applies(q, k, v));
  AttentionOptions causal;
  causal.causal = true;
  const torch::Tensor k64 = k.to(torch::kDouble), v64 = v.to(torch::kDouble);
  const torch::Tensor want = reference_attention(q.to(torch::kDouble), k64, v64, causal);
  CHECK(relative_error(decode_attention(q, k, v), want) < 1e-5);
  CHECK(relative_error(attention(q, k, v, causal), want) < 1e-5);
  const torch::Tensor qs = torch::randn({3, 4, std::min<int64_t>(t, 4), d});
  CHECK(relative_error(attention(qs, k, v, causal), reference_attention(qs.to(torch::kDouble), k64, v64, causal)) < 1e-5);
}

}  // namespace

TEST_CASE("decode attention (one query on a strided cache) is within 1e-5 of the float64 reference", "[attention]") {
  torch::manual_seed(4);
  // Key counts off the kernel's blocks of four, and head widths off its vectors.
  for (int64_t t : {1, 3, 7, 130, 700})
    for (int64_t d : {16, 12, 64}) check_decode_on_cache(t, d, torch::kFloat32);
  // Not for training, several queries, or other types.
  const torch::Tensor q = torch::randn({1, 2, 1, 8}, torch::requires_grad()), k = torch::randn({1, 2, 5, 8});
  CHECK_FALSE(decode_attention_applies(q, k, k));
  CHECK_FALSE(decode_attention_applies(torch::randn({1, 2, 3, 8}), k, k));
  CHECK_FALSE(decode_attention_applies(q.detach().to(torch::kDouble), k.to(torch::kDouble), k.to(torch::kDouble)));
}

TEST_CASE("decode attention over a bfloat16 cache equals float64 attention over the rounded keys and values",
          "[attention]") {
  torch::manual_seed(5);
  for (int64_t t : {1, 5, 130, 513})
    for (int64_t d : {12, 64}) check_decode_on_cache(t, d, torch::kBFloat16);
  const torch::Tensor q = torch::randn({1, 2, 1, 8}), k = torch::randn({1, 2, 5, 8});
  CHECK_FALSE(decode_attention_applies(q, k.to(torch::kBFloat16), k));  // keys and values of one type
}

namespace {

// Rows 0..4 on prefixes 1, 0, 1, 2, 1 (of 3), each then with its own
// positions: decode_attention_shared against float64 attention over each
// row's gathered copy, for either cache type, short and long runs.
void check_shared_prefix(int64_t d) {
  const torch::Tensor prefix_of = torch::tensor({1, 0, 1, 2, 1}, torch::kLong);
  for (const auto type : {torch::kFloat32, torch::kBFloat16})
    for (int64_t s : {1, 37})
      for (int64_t t : {1, 6}) {
        INFO("prefix " << s << ", own " << t << ", head width " << d << ", cache " << type);
        // Storage longer than what is filled, as LayerCache's is.
        const torch::Tensor pk = torch::randn({3, 4, s + 9, d}).to(type).narrow(2, 0, s);
        const torch::Tensor pv = torch::randn({3, 4, s + 9, d}).to(type).narrow(2, 0, s);
        const torch::Tensor k = torch::randn({5, 4, t + 9, d}).to(type).narrow(2, 0, t);
        const torch::Tensor v = torch::randn({5, 4, t + 9, d}).to(type).narrow(2, 0, t);
        const torch::Tensor q = torch::randn({5, 4, 1, d}) * 2.0;
        torch::NoGradGuard no_grad;
        const torch::Tensor k64 = torch::cat({pk.index_select(0, prefix_of), k}, 2).to(torch::kDouble);
        const torch::Tensor v64 = torch::cat({pv.index_select(0, prefix_of), v}, 2).to(torch::kDouble);
        AttentionOptions causal;
        causal.causal = true;
        const torch::Tensor want = reference_attention(q.to(torch::kDouble), k64, v64, causal);
        CHECK(relative_error(decode_attention_shared(q, pk, pv, prefix_of, k, v), want) < 1e-5);
      }
}

}  // namespace

TEST_CASE("decode attention over a prefix shared by rows equals float64 attention over each row's copy", "[attention]") {
  torch::manual_seed(7);
  for (int64_t d : {12, 64}) check_shared_prefix(d);
  const torch::Tensor q = torch::randn({2, 1, 1, 16}), k = torch::randn({2, 1, 3, 16});
  CHECK_THROWS_WITH(decode_attention_shared(q, k, k, torch::tensor({0, 2}, torch::kLong), k, k),
                    Catch::Contains("row 1 takes prefix 2 of 2"));
  CHECK_THROWS_WITH(decode_attention_shared(q, k.to(torch::kBFloat16), k.to(torch::kBFloat16), torch::tensor({0, 1}, torch::kLong), k, k),
                    Catch::Contains("one cache type"));
}

#include "model/attend_avx512.hpp"

// The AVX-512 kernel (model/attend_avx512.hpp) is what the two tests above
// run on a CPU that has it; hidden ([.avx512f]) so that ctest, through
// tests/run_or_skip.sh, says "skipped" where the CPU has not, instead of
// passing on the other kernel.
TEST_CASE("decode attention on AVX-512: every head width it takes, either cache, against float64", "[.avx512f][attention]") {
  torch::manual_seed(6);
  for (int64_t d : {16, 32, 48, 64, 80, 96, 112, 128}) REQUIRE(rows::avx512_attention_applies(d));
  for (int64_t d : {8, 12, 24, 144}) CHECK_FALSE(rows::avx512_attention_applies(d));
  // Key counts around its blocks of four keys, two values and 32 rows prefetched ahead.
  for (int64_t t : {1, 2, 5, 31, 33, 257})
    for (int64_t d : {16, 48, 128})
      for (const auto type : {torch::kFloat32, torch::kBFloat16}) check_decode_on_cache(t, d, type);
  for (int64_t d : {16, 128}) check_shared_prefix(d);
}

// oneDNN's brgemm for the float32 tiles (model/tile_product.hpp). Hidden
// ([.brgemm]): ctest runs it through tests/run_or_skip.sh, which skips it on
// a CPU without AVX-512, where every tile goes through ATen.
TEST_CASE("attention tile products on brgemm: every layout the kernel uses against float64", "[.brgemm][attention]") {
  REQUIRE(packed_linear_available());
  torch::manual_seed(9);
  struct Shape {
    int64_t m, k, n;
  };
  // Scores (queries x keys, heads of 64 and 16), P V, P^T dO, and edge
  // tiles; each operand dense, row-major or transposed, as the kernel makes them.
  for (const Shape& sh : {Shape{256, 64, 512}, Shape{256, 512, 64}, Shape{512, 256, 64}, Shape{37, 16, 5}, Shape{1, 64, 1}}) {
    for (const bool a_transposed : {false, true})
      for (const bool b_transposed : {false, true})
        for (const bool accumulate : {false, true}) {
          CAPTURE(sh.m, sh.k, sh.n, a_transposed, b_transposed, accumulate);
          const torch::Tensor a = a_transposed ? torch::randn({sh.k, sh.m}).t() : torch::randn({sh.m, sh.k});
          const torch::Tensor b = b_transposed ? torch::randn({sh.n, sh.k}).t() : torch::randn({sh.k, sh.n});
          torch::Tensor c = torch::randn({sh.m, sh.n});
          const torch::Tensor c0 = c.clone();
          REQUIRE(brgemm_tile_product({a.data_ptr<float>(), a.stride(0), a.stride(1)}, {b.data_ptr<float>(), b.stride(0), b.stride(1)},
                                      c.data_ptr<float>(), c.stride(0), sh.m, sh.k, sh.n, accumulate));
          torch::Tensor want = torch::mm(a.to(torch::kFloat64), b.to(torch::kFloat64));
          if (accumulate) want += c0.to(torch::kFloat64);
          CHECK((c.to(torch::kFloat64) - want).abs().max().item<double>() < 1e-4 * std::max<double>(1.0, std::sqrt(sh.k)));
        }
  }
  // Rows further apart than their width (interleaved heads): no brgemm in
  // oneDNN 2.6, so false, and the output untouched for ATen to write.
  {
    const torch::Tensor wide = torch::randn({64, 3 * 64});
    const torch::Tensor a = wide.narrow(1, 64, 64), b = torch::randn({64, 32});
    torch::Tensor c = torch::randn({64, 32});
    const torch::Tensor c0 = c.clone();
    CHECK_FALSE(brgemm_tile_product({a.data_ptr<float>(), a.stride(0), a.stride(1)}, {b.data_ptr<float>(), b.stride(0), b.stride(1)},
                                    c.data_ptr<float>(), c.stride(0), 64, 64, 32, false));
    CHECK(torch::equal(c, c0));
  }
  // The whole kernel in the decoder's layout, (B, T, H, D) seen as (B, H, T, D),
  // with brgemm tiles and with ATen's, against float64.
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  const int64_t b = 2, t = 700, h = 3, d = 64;
  const torch::Tensor q = (torch::randn({b, t, h, d}, f64) * 0.5).transpose(1, 2);
  const torch::Tensor k = (torch::randn({b, t, h, d}, f64) * 0.5).transpose(1, 2);
  const torch::Tensor v = torch::randn({b, t, h, d}, f64).transpose(1, 2);
  const torch::Tensor grad = torch::randn({b, h, t, d}, f64);
  const torch::Tensor mask = random_key_mask(b, t);
  const Result want = run(false, q, k, v, mask, grad, torch::kFloat64, true);
  for (const bool brgemm : {true, false}) {
    CAPTURE(brgemm);
    set_fused_attention_brgemm(brgemm);
    const Result got = run(true, q, k, v, mask, grad, torch::kFloat32, true);
    CHECK(relative_error(got.out, want.out) < 1e-5);
    CHECK(relative_error(got.dq, want.dq) < 1e-5);
    CHECK(relative_error(got.dk, want.dk) < 1e-5);
    CHECK(relative_error(got.dv, want.dv) < 1e-5);
  }
  set_fused_attention_brgemm(true);
}
