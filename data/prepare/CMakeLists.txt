# meshlm_prepare: assets to datasets (filters, dedup, the SDF check, point
# sampling, the report and the resume journal).
add_library(meshlm_prepare prepare.cpp dedup.cpp asset_result.cpp)
target_link_libraries(meshlm_prepare PUBLIC meshlm_data meshlm_io PRIVATE nlohmann_json::nlohmann_json)
