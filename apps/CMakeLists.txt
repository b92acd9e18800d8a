# Two binaries at the top of the build folder, where the README says they
# are: `meshlm` runs the commands that need no model without loading
# LibTorch and hands the others to `meshlm-torch` (apps/torch_commands.hpp).
add_library(meshlm_cli_common OBJECT run_app.cpp tokenize_command.cpp detokenize_command.cpp prepare_command.cpp
            compare_command.cpp launch_command.cpp corpus_command.cpp formats_command.cpp neighbours_command.cpp)
target_link_libraries(meshlm_cli_common PUBLIC meshlm_prepare meshlm_io meshlm_tokenizers meshlm_metrics meshlm_core CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json)

add_executable(meshlm meshlm.cpp)
target_link_libraries(meshlm PRIVATE meshlm_cli_common)

add_executable(meshlm-torch meshlm_torch.cpp generate_command.cpp train_command.cpp eval_command.cpp sweep_command.cpp
            self_sample_command.cpp)
target_link_libraries(meshlm-torch PRIVATE meshlm_cli_common meshlm_model meshlm_trainer meshlm_eval meshlm_sweep)
add_dependencies(meshlm meshlm-torch)  # one is no use without the other
set_target_properties(meshlm meshlm-torch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
