# meshlm_trainer: the training loop, checkpoints, schedule and run logs.
add_library(meshlm_trainer
  train_config.cpp
  schedule.cpp
  metrics_log.cpp
  checkpoint.cpp
  trainer.cpp
)
target_link_libraries(meshlm_trainer PUBLIC meshlm_model PRIVATE nlohmann_json::nlohmann_json)
target_precompile_headers(meshlm_trainer REUSE_FROM meshlm_model)
