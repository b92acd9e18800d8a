# meshlm_metrics: the mesh metrics, the retrieval baseline and eval summaries side by side, torch-free.
add_library(meshlm_metrics metrics.cpp bootstrap.cpp condition_accuracy.cpp summary_compare.cpp retrieval.cpp stretch_fit.cpp snap_fit.cpp shown_mesh.cpp)
target_link_libraries(meshlm_metrics PUBLIC meshlm_mesh meshlm_data PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(meshlm_metrics PUBLIC ${PROJECT_SOURCE_DIR})

# meshlm_eval: checkpoint evaluation and its report; reads weights through model/.
add_library(meshlm_eval evaluator.cpp report.cpp report_html.cpp mesh_viewer.cpp occupancy_eval.cpp run_probe.cpp self_sample.cpp)
target_link_libraries(meshlm_eval PUBLIC meshlm_metrics meshlm_model meshlm_io meshlm_core PRIVATE nlohmann_json::nlohmann_json)
target_precompile_headers(meshlm_eval REUSE_FROM meshlm_model)
