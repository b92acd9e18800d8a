# The data layer, no torch anywhere below: mesh core, readers and writers,
# tokenizers, datasets and the loader, and the prepare pipeline on top.
add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(tokenizers)

# meshlm_data: the HDF5 dataset and the loader that augments, tokenizes and
# batches its records.
add_library(meshlm_data dataset.cpp loader.cpp reference_corruption.cpp reference_neighbours.cpp)
target_link_libraries(meshlm_data PUBLIC meshlm_tokenizers meshlm_mesh meshlm_core PRIVATE ${HDF5_LIBRARIES})
target_include_directories(meshlm_data PRIVATE ${HDF5_INCLUDE_DIRS})

add_subdirectory(prepare)
