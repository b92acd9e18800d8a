// Float32 products of two activations (the fused attention's tiles, a
// weight's gradient dy^T x) on oneDNN's brgemm kernels, with each shape's
// primitive made once per thread. ATen would hand them to OpenBLAS, whose
// kernels are those of the core type it was told (AVX2 under
// OPENBLAS_CORETYPE=Haswell, on AVX-512 CPUs too), and making a oneDNN
// primitive per call costs as much as a tile's product.
#pragma once

#include <cstdint>

namespace meshlm {

// A float32 matrix view: element (r, c) at data[r * row_stride + c * col_stride].
struct FloatView {
  const float* data;
  int64_t row_stride, col_stride;
};

// c (m x n, rows ldc apart, columns adjacent) = a (m x k) b (k x n), or
// c += a b with accumulate. Inside a parallel region the product runs on the
// calling thread alone, outside it on oneDNN's threads. Returns false, and leaves c as it
// was, where oneDNN has no brgemm kernel for this shape and layout (an
// AVX2-only CPU, or strides it does not take); the caller then uses ATen.
bool brgemm_tile_product(FloatView a, FloatView b, float* c, int64_t ldc, int64_t m, int64_t k, int64_t n,
                         bool accumulate);

}  // namespace meshlm
