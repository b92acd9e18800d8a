#include "model/tile_product.hpp"

#include <array>
#include <map>

#include "model/onednn_engine.hpp"

namespace meshlm {
namespace {

using dnnl::memory;
using dt = memory::data_type;

// Shape, strides and accumulate: what a primitive is made for.
using Key = std::array<int64_t, 9>;

struct Kernel {
  bool brgemm = false;
  dnnl::matmul matmul;
  memory a, b, c;
};

Kernel make_kernel(const Key& key) {
  const auto [m, k, n, a_rs, a_cs, b_rs, b_cs, ldc, accumulate] = key;
  Kernel kernel;
  try {
    const memory::desc a_d({m, k}, dt::f32, memory::dims{a_rs, a_cs});
    const memory::desc b_d({k, n}, dt::f32, memory::dims{b_rs, b_cs});
    const memory::desc c_d({m, n}, dt::f32, memory::dims{ldc, 1});
    dnnl::primitive_attr attr;
    if (accumulate) {
      dnnl::post_ops sum;
      sum.append_sum(1.f);
      attr.set_post_ops(sum);
    }
    const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(a_d, b_d, c_d), attr, onednn_cpu_engine());
    if (!is_brgemm(pd.impl_info_str())) return kernel;
    kernel.matmul = dnnl::matmul(pd);
    kernel.a = memory(a_d, onednn_cpu_engine(), DNNL_MEMORY_NONE);
    kernel.b = memory(b_d, onednn_cpu_engine(), DNNL_MEMORY_NONE);
    kernel.c = memory(c_d, onednn_cpu_engine(), DNNL_MEMORY_NONE);
    kernel.brgemm = true;
  } catch (const dnnl::error&) {
    kernel.brgemm = false;  // no matmul for these strides: ATen's product
  }
  return kernel;
}

}  // namespace

bool brgemm_tile_product(FloatView a, FloatView b, float* c, int64_t ldc, int64_t m, int64_t k, int64_t n,
                         bool accumulate) {
  // Per thread: oneDNN's library scratchpad lets a primitive run only in the
  // thread that made it. Packed rows give each step its own last-tile sizes,
  // so the map is cleared past a bound (oneDNN caches the generated code).
  thread_local std::map<Key, Kernel> kernels;
  thread_local dnnl::stream stream(onednn_cpu_engine());
  constexpr std::size_t kMaxKernels = 256;
  const Key key{m, k, n, a.row_stride, a.col_stride, b.row_stride, b.col_stride, ldc, accumulate ? 1 : 0};
  auto it = kernels.find(key);
  if (it == kernels.end()) {
    if (kernels.size() >= kMaxKernels) kernels.clear();
    it = kernels.emplace(key, make_kernel(key)).first;
  }
  Kernel& kernel = it->second;
  if (!kernel.brgemm) return false;
  kernel.a.set_data_handle(const_cast<float*>(a.data));
  kernel.b.set_data_handle(const_cast<float*>(b.data));
  kernel.c.set_data_handle(c);
  kernel.matmul.execute(stream, {{DNNL_ARG_SRC, kernel.a}, {DNNL_ARG_WEIGHTS, kernel.b}, {DNNL_ARG_DST, kernel.c}});
  stream.wait();
  return true;
}

}  // namespace meshlm
