find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(sltune_tests
  model/plant_test.cpp
  model/inertia_box_test.cpp
  model/urdf_test.cpp
  model/urdf_kdl_test.cpp
  model/urdf_kdl_random_test.cpp
  control/sl_controller_test.cpp
  control/sampled_controller_test.cpp
  sim/reference_test.cpp
  sim/rollout_test.cpp
  sim/fast_rollout_test.cpp
  alloc_count.cpp
  sim/jet_rollout_test.cpp
  sim/substeps_test.cpp
  sim/sampled_margin_test.cpp
  sim/bandwidth_test.cpp
  sim/push_test.cpp
  sim/grasp_test.cpp
  sim/real_loop_test.cpp
  sim/task_reference_test.cpp
  io/problem_file_test.cpp
  io/gains_file_test.cpp
  io/controller_file_test.cpp
  io/problem_keys_test.cpp
  cli/cli_test.cpp
  eval/sampling_test.cpp
  eval/objective_test.cpp
  eval/evaluator_test.cpp
  eval/compare_test.cpp
  eval/verify_test.cpp
  eval/settled_rms_test.cpp
  eval/joint_limits_test.cpp
  eval/velocity_limits_test.cpp
  app/crosscheck_test.cpp
  io/mjcf_test.cpp
  tune/verdict_test.cpp
  tune/tuner_test.cpp
  tune/stage_test.cpp
  tune/adversarial_test.cpp
  io/tune_file_test.cpp
  io/tune_options_test.cpp
  cli/tune_cli_test.cpp
)
# KDL (double only, found by the top level for `sltune bench`) is the independent oracle of the
# URDF dynamics; urdfdom reads the URDFs.
target_link_libraries(sltune_tests PRIVATE sltune GTest::gtest_main NLopt::nlopt
                      urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES})
target_include_directories(sltune_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# MuJoCo itself is the oracle of the MJCF reader (MuJoCo's M(q) and bias of the same file).
if(SLTUNE_WITH_MUJOCO)
  target_link_libraries(sltune_tests PRIVATE ${MUJOCO_LIBRARY})
  target_include_directories(sltune_tests SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  set_source_files_properties(io/mjcf_test.cpp PROPERTIES COMPILE_DEFINITIONS SLTUNE_WITH_MUJOCO)
endif()
# Tests of internals name them from src/ ("tune/backend.hpp").
target_include_directories(sltune_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(sltune_tests PRIVATE ${SLTUNE_WARNINGS})
# Preloaded by the CLI tests to fail writes as a full disk would.
add_library(sltune_fail_write MODULE fault/fail_write.cpp)
target_link_libraries(sltune_fail_write PRIVATE ${CMAKE_DL_LIBS})
# SLTUNE_SANITIZED: the tests that run whole tunes take a small problem of the same shape there.
target_compile_definitions(sltune_tests PRIVATE
  SLTUNE_SANITIZED=$<BOOL:${SLTUNE_SANITIZE}>
  SLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SLTUNE_CLI="$<TARGET_FILE:sltune_cli>"
  SLTUNE_FAIL_WRITE_LIB="$<TARGET_FILE:sltune_fail_write>")
add_dependencies(sltune_tests sltune_cli sltune_fail_write)
gtest_discover_tests(sltune_tests DISCOVERY_TIMEOUT 60)

# The libFuzzer target over the readers, 60 s with a fixed seed (sanitizer build with clang).
if(SLTUNE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_executable(sltune_fuzz_inputs fuzz/inputs_fuzz.cpp)
  target_link_libraries(sltune_fuzz_inputs PRIVATE sltune)
  target_link_options(sltune_fuzz_inputs PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(sltune_fuzz_inputs PRIVATE SLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME fuzz_inputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh $<TARGET_FILE:sltune_fuzz_inputs>
                   ${PROJECT_SOURCE_DIR} 60)
  set_tests_properties(fuzz_inputs PROPERTIES TIMEOUT 300)
endif()

# A tiny project that uses the installed package (cmake --install + find_package(sltune)).
# Not in the sanitizer build: the consumer would need the sanitizer runtime too.
if(NOT SLTUNE_SANITIZE)
add_test(NAME consumer_find_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny_tune.yaml)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)
endif()

# examples/deploy_loop.cpp, so that it does not rot: half a second of the UR5e at 1 kHz.
add_test(NAME example_deploy_loop
         COMMAND sltune_deploy_loop ${PROJECT_SOURCE_DIR}/problems/ur5e_robust.yaml --seconds 0.5)
set_tests_properties(example_deploy_loop PROPERTIES TIMEOUT 120)

# The layers (docs/ARCHITECTURE.md): no header or source includes a layer after its own.
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.sh ${PROJECT_SOURCE_DIR})

# simulate + plot: every expected PNG exists, decodes and is 1600x1000; reports link only those.
# Not in the sanitizer build: its time is matplotlib's, and the Release run covers the program.
if(NOT SLTUNE_SANITIZE)
add_test(NAME plot_report
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot/plot_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(plot_report PROPERTIES TIMEOUT 300)
endif()

# The committed bits (tests/golden/): a short tune must reproduce them evaluation by evaluation.
# tools/test runs it again with an x86-64-v3 build, which also resumes this build's journal.
# Bits are promised per compiler: the golden files are GCC 12's.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_test(NAME golden_bits
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:sltune_cli>)
  set_tests_properties(golden_bits PROPERTIES TIMEOUT 300)
endif()

# An evaluation of 10^6 plants (horizon cut to 1 s) within 2 GB and within evaluation_bytes'
# estimate. Not in the sanitizer build, whose shadow memory is not the program's.
if(NOT SLTUNE_SANITIZE)
  add_executable(sltune_many_plants memory/many_plants.cpp)
  target_link_libraries(sltune_many_plants PRIVATE sltune)
  add_test(NAME memory_million_plants
           COMMAND sltune_many_plants ${PROJECT_SOURCE_DIR}/problems/ppr_robust.yaml 1000000 2048)
  set_tests_properties(memory_million_plants PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()

# Over MPI (-DSLTUNE_WITH_MPI=ON, tools/test's build-mpi/): mpiexec -np 2 against one process,
# byte for byte, and a failing rank.
if(SLTUNE_WITH_MPI)
  add_executable(sltune_mpi_probe mpi/evaluate_probe.cpp)
  target_link_libraries(sltune_mpi_probe PRIVATE sltune)
  foreach(check tune evaluation resume failure stop)
    add_test(NAME mpi_${check}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_mpi_test.sh ${check}
                     $<TARGET_FILE:sltune_cli> $<TARGET_FILE:sltune_mpi_probe> ${PROJECT_SOURCE_DIR})
    set_tests_properties(mpi_${check} PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  endforeach()
endif()
