# meshlm_trainer: the training loop, checkpoints, schedule and run logs.
add_library(meshlm_trainer
  train_config.cpp
  schedule.cpp
  metrics_log.cpp
  checkpoint.cpp
  trainer.cpp
  distributed.cpp
)
# c10d lives in libtorch_cpu; its Gloo headers need libgloo-dev.
find_library(GLOO_LIBRARY gloo REQUIRED)
target_link_libraries(meshlm_trainer PUBLIC meshlm_model meshlm_core PRIVATE nlohmann_json::nlohmann_json ${GLOO_LIBRARY})
target_precompile_headers(meshlm_trainer REUSE_FROM meshlm_model)

# meshlm_child_process: child processes for sweeps and `meshlm launch`; no torch.
add_library(meshlm_child_process child_process.cpp)
target_link_libraries(meshlm_child_process PUBLIC meshlm_data)

# meshlm_sweep: ablation sweeps, above both the trainer and the evaluator
# (each variant's training and evaluation run as `meshlm` child processes).
add_library(meshlm_sweep sweep.cpp sweep_rows.cpp sweep_table.cpp)
target_link_libraries(meshlm_sweep PUBLIC meshlm_trainer meshlm_child_process PRIVATE meshlm_metrics nlohmann_json::nlohmann_json)
target_precompile_headers(meshlm_sweep REUSE_FROM meshlm_model)
