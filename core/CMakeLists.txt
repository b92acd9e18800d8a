# meshlm_core: torch-free pieces every layer uses (errors, the config reader,
# checkpoint folders, the safetensors header, child processes, the machine
# share). Includes nothing else of the project.
add_library(meshlm_core
  machine_share.cpp
  atomic_file.cpp
  parallel_for.cpp
  config_reader.cpp
  checkpoint_folder.cpp
  safetensors_header.cpp
  child_process.cpp
  tfevents.cpp
  svg_plot.cpp
  probe_log.cpp
  csv_table.cpp
  cpu_features.cpp
  heap_policy.cpp
  run_folder.cpp
)
target_include_directories(meshlm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(meshlm_core PUBLIC yaml-cpp PRIVATE nlohmann_json::nlohmann_json)
