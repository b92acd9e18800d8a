# meshlm_io: mesh readers and writers for every format, point clouds as .npy,
# token streams as JSONL.
add_library(meshlm_io
  mesh_io.cpp
  text_mesh_readers.cpp
  gltf_reader.cpp
  assimp_reader.cpp
  pmd_reader.cpp
  mesh_files.cpp
  load_quantized.cpp
  npy.cpp
  token_jsonl.cpp
)
# GCC 12 warns inside OpenMesh's inlined property code, not about ours.
set_source_files_properties(mesh_io.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_link_libraries(meshlm_io PUBLIC meshlm_mesh PRIVATE assimp::assimp OpenMeshCore nlohmann_json::nlohmann_json)
