# meshlm_data: mesh I/O, cleaning, quantization, tokenizers. No torch here.
add_library(meshlm_data
  merge_vertices.cpp
  mesh_io.cpp
  text_mesh_readers.cpp
  gltf_reader.cpp
  assimp_reader.cpp
  pmd_reader.cpp
  quantize.cpp
  clean.cpp
  sort.cpp
  load_quantized.cpp
  triangle_set.cpp
  tokenizer.cpp
  mesh_files.cpp
  token_jsonl.cpp
  config_reader.cpp
  point_cloud.cpp
  npy.cpp
  watertight.cpp
  chamfer.cpp
  point_index.cpp
  checkpoint_folder.cpp
  safetensors_header.cpp
  dedup.cpp
  dataset.cpp
  asset_result.cpp
  prepare.cpp
  loader.cpp
  tokenizers/adjacent_strips.cpp
  tokenizers/strip_codec.cpp
  tokenizers/naive.cpp
  tokenizers/unsort.cpp
  tokenizers/amt.cpp
  tokenizers/amt_swap.cpp
  tokenizers/polygen_amt.cpp
)
target_include_directories(meshlm_data PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(meshlm_data PUBLIC Eigen3::Eigen yaml-cpp PRIVATE assimp::assimp meshlm_openvdb ${HDF5_LIBRARIES} OpenMeshCore nlohmann_json::nlohmann_json)
target_include_directories(meshlm_data PRIVATE ${HDF5_INCLUDE_DIRS})
