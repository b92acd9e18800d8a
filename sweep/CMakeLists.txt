# meshlm_sweep: ablation sweeps, above both the trainer and the evaluator
# (each variant's training and evaluation run as `meshlm` child processes).
add_library(meshlm_sweep sweep.cpp sweep_rows.cpp sweep_table.cpp)
target_link_libraries(meshlm_sweep PUBLIC meshlm_trainer meshlm_core PRIVATE meshlm_metrics nlohmann_json::nlohmann_json)
target_precompile_headers(meshlm_sweep REUSE_FROM meshlm_model)
