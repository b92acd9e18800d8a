# meshlm_trainer: the training loop, checkpoints, schedule and run logs.
add_library(meshlm_trainer
  train_config.cpp
  schedule.cpp
  metrics_log.cpp
  checkpoint.cpp
  trainer.cpp
  weight_average.cpp
  distributed.cpp
)
# c10d lives in libtorch_cpu; its Gloo headers need libgloo-dev.
find_library(GLOO_LIBRARY gloo REQUIRED)
target_link_libraries(meshlm_trainer PUBLIC meshlm_model meshlm_core PRIVATE nlohmann_json::nlohmann_json ${GLOO_LIBRARY})
target_precompile_headers(meshlm_trainer REUSE_FROM meshlm_model)
