find_package(benchmark REQUIRED)
add_executable(bench_tokenizers bench_tokenizers.cpp)
target_link_libraries(bench_tokenizers PRIVATE meshlm_data benchmark::benchmark)
target_include_directories(bench_tokenizers PRIVATE ${PROJECT_SOURCE_DIR})
