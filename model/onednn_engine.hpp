// The one oneDNN CPU engine of the process, and which of its matmul
// implementations read a layout chosen once (its brgemm kernels).
#pragma once

#include <string>

#include <oneapi/dnnl/dnnl.hpp>

namespace meshlm {

inline dnnl::engine& onednn_cpu_engine() {
  static dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  return engine;
}

// Stock oneDNN dispatches the float32 brgemm matmul on AVX-512 and AMX only
// (its AVX2 one is opt-in: uxlfoundation/oneDNN#1486); its `gemm` matmul
// calls an sgemm that packs at every call as BLAS does, its `ref` is slow.
inline bool is_brgemm(const std::string& impl) { return impl.rfind("brg", 0) == 0; }

}  // namespace meshlm
