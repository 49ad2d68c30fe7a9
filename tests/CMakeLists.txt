find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(sltune_tests
  model/plant_test.cpp
  control/sl_controller_test.cpp
  sim/reference_test.cpp
  sim/rollout_test.cpp
  sim/jet_rollout_test.cpp
  io/problem_file_test.cpp
  io/gains_file_test.cpp
  cli/cli_test.cpp
)
target_link_libraries(sltune_tests PRIVATE sltune GTest::gtest_main)
target_compile_options(sltune_tests PRIVATE ${SLTUNE_WARNINGS})
target_compile_definitions(sltune_tests PRIVATE
  SLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SLTUNE_CLI="$<TARGET_FILE:sltune_cli>")
add_dependencies(sltune_tests sltune_cli)
gtest_discover_tests(sltune_tests DISCOVERY_TIMEOUT 60)
