find_package(benchmark REQUIRED)
add_executable(bench_tokenizers bench_tokenizers.cpp)
target_link_libraries(bench_tokenizers PRIVATE meshlm_io meshlm_tokenizers benchmark::benchmark)
target_include_directories(bench_tokenizers PRIVATE ${PROJECT_SOURCE_DIR})

# The CPU's own FMA peak, which the model benchmarks print their rates against.
add_library(meshlm_machine_peak STATIC machine_peak.cpp)
target_link_libraries(meshlm_machine_peak PUBLIC meshlm_core)

add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE meshlm_model meshlm_machine_peak)
target_precompile_headers(bench_model REUSE_FROM meshlm_model)
target_compile_definitions(bench_model PRIVATE MESHLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_data bench_data.cpp)
target_link_libraries(bench_data PRIVATE meshlm_prepare)
target_compile_definitions(bench_data PRIVATE MESHLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_large_dataset bench_large_dataset.cpp)
target_link_libraries(bench_large_dataset PRIVATE meshlm_prepare)

add_executable(bench_attention bench_attention.cpp)
target_link_libraries(bench_attention PRIVATE meshlm_model)
target_include_directories(bench_attention PRIVATE ${PROJECT_SOURCE_DIR})
target_precompile_headers(bench_attention REUSE_FROM meshlm_model)

add_executable(bench_metrics bench_metrics.cpp)
target_link_libraries(bench_metrics PRIVATE meshlm_metrics meshlm_io)

add_executable(bench_packing bench_packing.cpp)
target_link_libraries(bench_packing PRIVATE meshlm_trainer)
target_precompile_headers(bench_packing REUSE_FROM meshlm_model)
target_compile_definitions(bench_packing PRIVATE MESHLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(encoder_separation encoder_separation.cpp)
target_link_libraries(encoder_separation PRIVATE meshlm_model)
target_precompile_headers(encoder_separation REUSE_FROM meshlm_model)

add_executable(bpt_choices bpt_choices.cpp)
target_link_libraries(bpt_choices PRIVATE meshlm_prepare)

add_executable(edgebreaker_choices edgebreaker_choices.cpp)
target_link_libraries(edgebreaker_choices PRIVATE meshlm_prepare)

add_executable(bench_generation bench_generation.cpp)
target_link_libraries(bench_generation PRIVATE meshlm_model meshlm_machine_peak)
target_precompile_headers(bench_generation REUSE_FROM meshlm_model)
target_compile_definitions(bench_generation PRIVATE MESHLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(scale_inputs scale_inputs.cpp)
target_link_libraries(scale_inputs PRIVATE meshlm_prepare)

add_executable(bench_packed_linear bench_packed_linear.cpp)
target_link_libraries(bench_packed_linear PRIVATE meshlm_model meshlm_machine_peak)
target_precompile_headers(bench_packed_linear REUSE_FROM meshlm_model)
