# meshlm_mesh: the mesh core (clean, quantize, sort, point clouds, Chamfer,
# the watertight surface).
add_library(meshlm_mesh
  merge_vertices.cpp
  quantize.cpp
  clean.cpp
  sort.cpp
  triangle_set.cpp
  point_cloud.cpp
  point_index.cpp
  chamfer.cpp
  watertight.cpp
  surface_sampling.cpp
  iso_surface.cpp
  mesh_connectivity.cpp
)
target_link_libraries(meshlm_mesh PUBLIC meshlm_core Eigen3::Eigen PRIVATE meshlm_openvdb)
