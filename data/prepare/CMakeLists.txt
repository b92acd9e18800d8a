# meshlm_prepare: assets to datasets (filters, dedup, the SDF check, point
# sampling, the report and the resume journal), and tokenize_files (mesh
# files to token records, `meshlm tokenize`).
add_library(meshlm_prepare prepare.cpp dedup.cpp asset_result.cpp tokenize_files.cpp select_records.cpp)
target_link_libraries(meshlm_prepare PUBLIC meshlm_data meshlm_io PRIVATE nlohmann_json::nlohmann_json)
