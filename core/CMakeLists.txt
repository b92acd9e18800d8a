# meshlm_core: small pieces every layer may use, without torch.
add_library(meshlm_core machine_share.cpp)
target_include_directories(meshlm_core PUBLIC ${PROJECT_SOURCE_DIR})
