# meshlm_model: the torch modules, weights I/O and generation. The only
# library whose sources include <torch/torch.h>, through one precompiled header.
add_library(meshlm_model
  model_config.cpp
  attention.cpp
  fused_attention.cpp
  decode_attention.cpp
  attention_rows.cpp
  attend_avx512.cpp
  kv_cache.cpp
  opt_decoder.cpp
  point_encoder.cpp
  mesh_lm.cpp
  safetensors.cpp
  weights.cpp
  generator.cpp
  model_file.cpp
  mesh_generation.cpp
  teacher_forcing.cpp
  occupancy.cpp
  candidates.cpp
  packed_linear.cpp
  tile_product.cpp
  step_packed_linear.cpp
)
# oneDNN (libdnnl-dev): the library LibTorch already runs on, for matmuls
# whose weights are packed once (packed_linear.cpp alone includes it).
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)
target_link_libraries(meshlm_model PUBLIC meshlm_data meshlm_core ${TORCH_LIBRARIES} PRIVATE nlohmann_json::nlohmann_json ${DNNL_LIBRARY})
target_include_directories(meshlm_model PRIVATE ${DNNL_INCLUDE_DIR})
# The OpenMP runtime LibTorch runs on (libgomp), for a generation thread's own
# thread count (candidates.cpp), and -fopenmp: without _OPENMP, ATen's inline
# at::parallel_for (the attention kernels' loop over batch x heads) runs
# every slice on the calling thread. PUBLIC, so that every target that reuses
# this precompiled header compiles with the same flags.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(meshlm_model PRIVATE ${OpenMP_CXX_LIBRARIES})
target_compile_options(meshlm_model PUBLIC ${OpenMP_CXX_FLAGS})
target_compile_options(meshlm_model PUBLIC ${TORCH_CXX_FLAGS})
target_precompile_headers(meshlm_model PRIVATE <torch/torch.h>)
# The attention's row kernels: `omp simd` reductions (no OpenMP runtime), no
# FP-exception semantics (so the clamp in exp does not block vectorizing), and
# no torch header, so no precompiled header either.
set_source_files_properties(attention_rows.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-fno-trapping-math"
                            SKIP_PRECOMPILE_HEADERS ON)
# tile_product.cpp: oneDNN only, no torch header; attend_avx512.cpp: intrinsics only.
set_source_files_properties(tile_product.cpp attend_avx512.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
