add_executable(meshlm meshlm.cpp tokenize_command.cpp detokenize_command.cpp generate_command.cpp prepare_command.cpp train_command.cpp eval_command.cpp sweep_command.cpp launch_command.cpp compare_command.cpp)
target_link_libraries(meshlm PRIVATE meshlm_data meshlm_model meshlm_trainer meshlm_eval meshlm_sweep CLI11::CLI11)
# The binary at the top of the build folder, where the README says it is.
set_target_properties(meshlm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
