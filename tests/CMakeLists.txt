find_package(Catch2 REQUIRED)

add_executable(meshlm_tests
  main.cpp
  test_quantize.cpp
  test_clean_sort.cpp
  test_amt_cases.cpp
  test_other_tokenizers.cpp
  test_bpt.cpp
  test_edgebreaker.cpp
  test_roundtrip_property.cpp
  test_decode_errors.cpp
  test_mesh_io.cpp
  test_reference_conformance.cpp
  test_cli.cpp
  test_config.cpp
  test_prepare.cpp
  test_metrics.cpp
  test_condition_and_intervals.cpp
  test_machine_share.cpp
  test_assimp_formats.cpp
  test_core_helpers.cpp
  test_probe_log.cpp
  test_occupancy_data.cpp
  test_retrieval.cpp
  test_select_records.cpp
  test_paired_and_connectivity.cpp
  test_heap_policy.cpp
  test_reference_corruption.cpp
  test_stretch_fit.cpp
)
target_link_libraries(meshlm_tests PRIVATE meshlm_core meshlm_prepare meshlm_io meshlm_metrics Catch2::Catch2 nlohmann_json::nlohmann_json
                      ${HDF5_LIBRARIES})
target_include_directories(meshlm_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(meshlm_tests PRIVATE
  MESHLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MESHLM_BINARY="$<TARGET_FILE:meshlm>")
add_dependencies(meshlm_tests meshlm meshlm-torch)

include(Catch)
catch_discover_tests(meshlm_tests)

# Hidden tests that need what a clone may lack: one ctest entry each, which
# ctest reports as skipped (exit 77) where it is missing.
set(MESHLM_SHARED_DEV ${PROJECT_SOURCE_DIR}/../shared/corpus/dev CACHE PATH "The dev corpus beside the repository (optional)")
add_test(NAME shared-dev-corpus:reference-tokens,round-trips,prepare
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh dir:${MESHLM_SHARED_DEV} $<TARGET_FILE:meshlm_tests> [shared])
set_tests_properties(shared-dev-corpus:reference-tokens,round-trips,prepare PROPERTIES SKIP_RETURN_CODE 77)

# Tests of the torch layers, in their own binary so that the data tests
# build without torch.
add_executable(meshlm_model_tests
  main.cpp
  test_safetensors.cpp
  test_model_parity.cpp
  test_fused_attention.cpp
  test_generation.cpp
  test_batched_generation.cpp
  test_tensorboard.cpp
  test_trainer.cpp
  test_eval.cpp
  test_distributed.cpp
  test_run_folder.cpp
  test_packing.cpp
  test_pretraining.cpp
  test_weight_average.cpp
  test_training_probe.cpp
  test_shipped_configs.cpp
  test_settings_table.cpp
  test_candidates.cpp
  test_self_sample.cpp
  test_occupancy_metrics.cpp
  test_reference_model.cpp
  test_packed_linear.cpp
)
target_link_libraries(meshlm_model_tests PRIVATE meshlm_model meshlm_trainer meshlm_eval meshlm_sweep meshlm_prepare Catch2::Catch2
                      nlohmann_json::nlohmann_json)
target_compile_definitions(meshlm_model_tests PRIVATE
  MESHLM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MESHLM_BINARY="$<TARGET_FILE:meshlm>")
add_dependencies(meshlm_model_tests meshlm meshlm-torch)
target_precompile_headers(meshlm_model_tests REUSE_FROM meshlm_model)
catch_discover_tests(meshlm_model_tests)
# oneDNN's float32 brgemm, which reads packed weights, runs on AVX-512 (avx512_core) and AMX only.
add_test(NAME avx512-brgemm:step-packed-linear-gradients,packed-once-per-step,attention-tile-products
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh cpu:avx512bw $<TARGET_FILE:meshlm_model_tests> [brgemm])
set_tests_properties(avx512-brgemm:step-packed-linear-gradients,packed-once-per-step,attention-tile-products PROPERTIES SKIP_RETURN_CODE 77)
# The decode attention's AVX-512 kernel (model/attend_avx512.hpp).
add_test(NAME avx512f:decode-attention-kernel
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh cpu:avx512f $<TARGET_FILE:meshlm_model_tests> [avx512f])
set_tests_properties(avx512f:decode-attention-kernel PROPERTIES SKIP_RETURN_CODE 77)
# oneDNN's bfloat16 brgemm on the CPU's own bfloat16 units (AVX512_BF16, which AMX CPUs have too).
add_test(NAME avx512-bf16:packed-bfloat16-linear,bf16-generation-on-packed-weights,bf16-packed-encoder
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh cpu:avx512_bf16 $<TARGET_FILE:meshlm_model_tests> [brgemm-bf16])
set_tests_properties(avx512-bf16:packed-bfloat16-linear,bf16-generation-on-packed-weights,bf16-packed-encoder PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME netns-two-hosts:data-parallel-losses,dead-or-silent-host-stops-the-other
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh netns $<TARGET_FILE:meshlm_model_tests> [netns])
set_tests_properties(netns-two-hosts:data-parallel-losses,dead-or-silent-host-stops-the-other
                     PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME small-tmpfs:full-disk-checkpoint-and-eval-fail-by-name-and-rerun
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh smallfs $<TARGET_FILE:meshlm_model_tests> [smallfs])
set_tests_properties(small-tmpfs:full-disk-checkpoint-and-eval-fail-by-name-and-rerun PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME small-tmpfs:full-disk-prepare-fails-by-name-and-reruns-identically
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_or_skip.sh smallfs $<TARGET_FILE:meshlm_tests> [smallfs])
set_tests_properties(small-tmpfs:full-disk-prepare-fails-by-name-and-reruns-identically PROPERTIES SKIP_RETURN_CODE 77)

# ctest splits a discovered name at ';', and Catch2 v2 passes a name that
# matches nothing: a test name with ';' would pass without running.
add_test(NAME tests:no-semicolon-in-a-test-name
         COMMAND sh -c "! grep -n 'TEST_CASE(\"[^\"]*;' ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")

# README.md and docs/ point only at paths that exist.
add_test(NAME docs:every-path-and-link-resolves
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_docs.sh ${PROJECT_SOURCE_DIR})

# docs/commands.md's reference part is every subcommand's --help as the
# binary prints it (scripts/write_commands_doc.sh rewrites it).
add_test(NAME docs:commands-match-help
         COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/write_commands_doc.sh --check ${CMAKE_BINARY_DIR})

# The scripts whose figures the docs quote, on folders with known answers.
add_test(NAME scripts:convert-shapevae-bit-for-bit-in-both-layouts
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_convert_shapevae.py $<TARGET_FILE:meshlm>)
add_test(NAME scripts:per-shape-summary-known-answers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_per_shape_summary.py)
add_test(NAME scripts:same-generations-known-answers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_same_generations.py)
