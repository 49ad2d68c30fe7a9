cmake_minimum_required(VERSION 3.25)
project(sltune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(SLTUNE_WERROR "Treat warnings as errors" OFF)
option(SLTUNE_BUILD_TESTS "Build the tests" ON)
# The instruction set (-march=): `native`, the building machine's (the batched rollout then uses
# its widest SIMD vectors), or a fixed level every machine of a kind has, e.g. x86-64-v3 (AVX2 +
# FMA) for a package; empty for the compiler's default. Every x86-64 level with FMA gives the
# same bits as native (tools/test checks x86-64-v3 against tests/golden/).
set(SLTUNE_ARCH native CACHE STRING "-march= of the build: native, x86-64-v3, ... or empty")
# An AddressSanitizer + UndefinedBehaviorSanitizer build of everything (tools/test runs the whole
# suite in one, in build-asan/); with clang it also builds the libFuzzer target over the readers.
option(SLTUNE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# Scale-out over MPI ranks (mpirun -np N sltune tune ...): Debian's libopenmpi-dev, openmpi-bin.
option(SLTUNE_WITH_MPI "Distribute evaluations over MPI ranks" OFF)
# The largest URDF tree the library instantiates, 1 to 7 joints: each size is its reference and
# fast rollouts in double and Jet, half of the library's build. tools/test's MPI check build,
# whose checks run closed-form plants only, takes 1.
set(SLTUNE_URDF_JOINTS 7 CACHE STRING "Largest URDF tree instantiated: 1 to 7 joints")
if(NOT SLTUNE_URDF_JOINTS MATCHES "^[1-7]$")
  message(FATAL_ERROR "SLTUNE_URDF_JOINTS=${SLTUNE_URDF_JOINTS}: expected 1 to 7")
endif()
if(SLTUNE_SANITIZE)
  # -O1 (after the build type's -O3, so it wins), as the sanitizers advise for a usable speed:
  # measured here, clang with ASan + UBSan compiles the fast rollout of the 6-joint URDF tree
  # in 72 s at -O1 and 103 s at -O3 (the seven sizes in one file took 829 s at -O3).
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python module (python/, `import sltune`): AUTO builds it when pybind11 and NumPy are found
# for the interpreter (Debian's /usr/bin/python3 by default, the one with NumPy, whatever python3
# comes first on PATH). Off in a sanitizer build (Python would need the sanitizer runtime
# preloaded) and in an MPI build (the module does not start MPI).
set(SLTUNE_PYTHON AUTO CACHE STRING "Build the Python module: ON, OFF or AUTO")
set_property(CACHE SLTUNE_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(sltune_python OFF)
if(SLTUNE_PYTHON AND NOT SLTUNE_SANITIZE AND NOT SLTUNE_WITH_MPI)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter of the Python module")
  endif()
  if(SLTUNE_PYTHON STREQUAL "AUTO")
    find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy QUIET)
    find_package(pybind11 2.10 CONFIG QUIET)
  else()
    find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
    find_package(pybind11 2.10 CONFIG REQUIRED)
  endif()
  if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
    set(sltune_python ON)
  endif()
endif()
message(STATUS "sltune: Python module ${sltune_python}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(urdfdom REQUIRED)
# urdfdom parses with TinyXML and keeps no positions: the reader asks TinyXML for the line.
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(xsimd 8 REQUIRED)
if(SLTUNE_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
if(TARGET yaml-cpp AND NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp INTERFACE IMPORTED)
  set_target_properties(yaml-cpp::yaml-cpp PROPERTIES INTERFACE_LINK_LIBRARIES yaml-cpp)
endif()

set(SLTUNE_WARNINGS -Wall -Wextra -Wpedantic)
if(SLTUNE_WERROR)
  list(APPEND SLTUNE_WARNINGS -Werror)
endif()
if(SLTUNE_ARCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 with AVX-512 reports Eigen's partial-packet loads as out of bounds (GCC bug 106247,
  # Eigen issue 2506) and its own _mm512_undefined_pd() as uninitialised: false positives.
  list(APPEND SLTUNE_WARNINGS -Wno-array-bounds -Wno-maybe-uninitialized -Wno-uninitialized)
endif()

# The URDF trees' instantiations (SLTUNE_URDF_PLANTS: 1 to SLTUNE_URDF_JOINTS joints) of the
# reference rollout and, in two files, of the fast one, generated into the build folder so that
# they compile side by side: a file per group of sizes.
set(sltune_urdf_sources)
foreach(group "reference;rollout_impl.hpp;ROLLOUT;1;2;3;4;5;6;7"
              "fast;fast_rollout_impl.hpp;FAST;1;2;3;4" "fast;fast_rollout_impl.hpp;FAST;5;6;7")
  list(POP_FRONT group KIND IMPL macro)
  if(SLTUNE_URDF_JOINTS LESS 7)  # only the sizes up to it
    math(EXPR above "${SLTUNE_URDF_JOINTS} + 1")
    list(FILTER group EXCLUDE REGEX "^[${above}-7]$")
  endif()
  if(NOT group)
    continue()
  endif()
  string(REPLACE ";" ", " SIZES "${group}")
  set(INSTANCES "")
  foreach(n IN LISTS group)
    string(APPEND INSTANCES "SLTUNE_${macro}_TEMPLATES(UrdfRobot${n}, )\n")
  endforeach()
  list(GET group 0 first)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/generated/${KIND}_rollout_urdf${first}.cpp)
  configure_file(src/sim/urdf_instances.cpp.in ${file} @ONLY)
  list(APPEND sltune_urdf_sources ${file})
  if(KIND STREQUAL "fast" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # A file of several sizes x four scalars outgrows GCC's unit-growth budget (40 %), which then
    # stops inlining the tree's recursions into the time loop: the 6-joint batch measured 30 %
    # slower (1070 against 780 us a plant, AVX-512), and slower still with a second kernel.
    set_source_files_properties(${file} PROPERTIES COMPILE_OPTIONS --param=inline-unit-growth=100)
  endif()
endforeach()

add_library(sltune
  src/control/loop_poles.cpp
  src/sim/robot.cpp
  src/sim/rollout.cpp
  src/sim/fast_rollout.cpp
  ${sltune_urdf_sources}
  src/sim/problem.cpp
  src/sim/path.cpp
  src/eval/sampling.cpp
  src/eval/objective.cpp
  src/eval/plan.cpp
  src/eval/evaluator.cpp
  src/eval/reduction.cpp
  src/eval/constraints.cpp
  src/eval/compare.cpp
  src/eval/verify.cpp
  src/eval/cluster.cpp
  src/tune/design_space.cpp
  src/tune/tuner.cpp
  src/tune/search.cpp
  src/tune/stage.cpp
  src/tune/shared_log.cpp
  src/tune/tune_options.cpp
  src/tune/nlopt_backend.cpp
  src/tune/ceres_backend.cpp
  src/io/yaml_reader.cpp
  src/io/problem_file.cpp
  src/io/tune_file.cpp
  src/io/gains_file.cpp
  src/io/controller_file.cpp
  src/io/sha256.cpp
  src/io/outputs.cpp
  src/io/journal.cpp
  src/io/tune_report.cpp
  src/io/compare_report.cpp
  src/io/verify_report.cpp
  src/io/urdf_file.cpp
  src/io/mjcf_file.cpp
  src/io/task_reference.cpp
  src/app/verdict.cpp
  src/app/run_tune.cpp
  src/app/checks.cpp
  src/app/session.cpp
  src/app/crosscheck.cpp
  src/version.cpp
)
add_library(sltune::sltune ALIAS sltune)
if(sltune_python)
  set_target_properties(sltune PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into _core.so
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
set_source_files_properties(src/version.cpp PROPERTIES COMPILE_DEFINITIONS
  "SLTUNE_VERSION=\"${PROJECT_VERSION}\";SLTUNE_BUILD_INFO=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}, SLTUNE_ARCH=${SLTUNE_ARCH}\"")
target_include_directories(sltune PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The internal headers one layer shares with another (eval/transport.hpp: tune's shared log sends
# its records as the Evaluator sends its summaries), never installed.
target_include_directories(sltune PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sltune
  PUBLIC Eigen3::Eigen Ceres::ceres OpenMP::OpenMP_CXX
  PRIVATE yaml-cpp::yaml-cpp nlohmann_json::nlohmann_json NLopt::nlopt Boost::headers
          urdfdom::urdfdom_model ${TINYXML_LIBRARY})
# Header-only; its exported target also names an xtl library that Debian does not ship.
target_include_directories(sltune SYSTEM PRIVATE $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(sltune PRIVATE ${SLTUNE_WARNINGS})
target_compile_definitions(sltune PUBLIC SLTUNE_URDF_JOINTS=${SLTUNE_URDF_JOINTS})  # AnyPlant's
if(SLTUNE_WITH_MPI)
  # Only cluster.cpp speaks MPI; nothing of it shows in the public headers.
  target_link_libraries(sltune PRIVATE MPI::MPI_CXX)
  set_source_files_properties(src/eval/cluster.cpp PROPERTIES COMPILE_DEFINITIONS SLTUNE_WITH_MPI)
endif()
# MuJoCo is optional: without it `sltune crosscheck` and the MJCF reader say in one line that
# this build has none.
# Found by hand: Debian 12's mujocoConfig.cmake names /usr/include/libqhull_r, which
# libmujoco-dev does not depend on, and CMake refuses a target with a missing include path.
find_library(MUJOCO_LIBRARY mujoco)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
if(MUJOCO_LIBRARY AND MUJOCO_INCLUDE_DIR)
  set(SLTUNE_WITH_MUJOCO ON)
else()
  set(SLTUNE_WITH_MUJOCO OFF)
endif()
if(SLTUNE_WITH_MUJOCO)
  target_link_libraries(sltune PRIVATE ${MUJOCO_LIBRARY})
  target_include_directories(sltune SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  set_source_files_properties(src/app/crosscheck.cpp src/io/mjcf_file.cpp PROPERTIES
                              COMPILE_DEFINITIONS SLTUNE_WITH_MUJOCO)
endif()
if(SLTUNE_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # Coverage for the fuzzer where it looks (the readers), not in the rollout (a 10x slower suite).
  file(GLOB io_sources CONFIGURE_DEPENDS src/io/*.cpp)
  set_source_files_properties(${io_sources} PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()
if(SLTUNE_ARCH)
  # Public: Eigen's alignment of fixed-size types (a Jet's derivatives, say) depends on the
  # instruction set, so every user of the library's types must be built with the same one.
  target_compile_options(sltune PUBLIC -march=${SLTUNE_ARCH})
endif()
# The same contraction of a*b + c into an FMA for every tuning: GCC tuned for AMD Zen (what
# -march=native means there) declines to contract inside chains of operations up to 256 bits wide
# (--param avoid-fma-max-bits: 256 for -mtune=znver4, 0 for generic tuning as x86-64-v3 has), so
# the last bits of the two builds' Jet gradients differed here; an AVX2 Zen machine's 256-bit
# batches fall under it too. Per the consumer's compiler (clang has no such parameter).
target_compile_options(sltune PUBLIC $<$<CXX_COMPILER_ID:GNU>:--param=avoid-fma-max-bits=0>)

add_executable(sltune_cli tools/sltune/main.cpp tools/sltune/bench.cpp)
set_target_properties(sltune_cli PROPERTIES OUTPUT_NAME sltune RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# `sltune bench` times a URDF stage against KDL 1.5 (double only, never in the library) and the
# library's SIMD batch (src/sim/simd.hpp, xsimd).
find_package(orocos_kdl REQUIRED)
target_link_libraries(sltune_cli PRIVATE sltune CLI11::CLI11 nlohmann_json::nlohmann_json
                      urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES})
target_include_directories(sltune_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(sltune_cli SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS}
                           $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
include(GNUInstallDirs)
target_compile_definitions(sltune_cli PRIVATE
  SLTUNE_PLOT_SCRIPT_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/tools/plot"
  SLTUNE_PLOT_SCRIPT_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/sltune/plot"
  SLTUNE_PROBLEMS_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/problems"
  SLTUNE_PROBLEMS_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/sltune/problems")
target_compile_options(sltune_cli PRIVATE ${SLTUNE_WARNINGS})

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS sltune EXPORT sltuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS sltune_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY problems robots DESTINATION ${CMAKE_INSTALL_DATADIR}/sltune)
install(DIRECTORY tools/plot DESTINATION ${CMAKE_INSTALL_DATADIR}/sltune
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(EXPORT sltuneTargets NAMESPACE sltune:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sltune)
configure_package_config_file(cmake/sltuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sltuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sltune)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sltuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sltuneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sltuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sltune)

# A measurement: how close one design can come to dominating a problem's own gains (README).
# Built with -DSLTUNE_TOOLS=ON or on request: cmake --build build --target sltune_frontier.
option(SLTUNE_TOOLS "Also build the measurement tools (sltune_frontier) by default" OFF)
if(SLTUNE_TOOLS)
  add_executable(sltune_frontier tools/frontier/main.cpp)
else()
  add_executable(sltune_frontier EXCLUDE_FROM_ALL tools/frontier/main.cpp)
endif()
target_link_libraries(sltune_frontier PRIVATE sltune CLI11::CLI11 NLopt::nlopt)
target_compile_options(sltune_frontier PRIVATE ${SLTUNE_WARNINGS})
set_target_properties(sltune_frontier PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The controller as deployed (examples/deploy_loop.cpp, docs/deploy.md): a plain 1 kHz loop
# against a simulated arm; a test runs it briefly.
add_executable(sltune_deploy_loop examples/deploy_loop.cpp)
target_link_libraries(sltune_deploy_loop PRIVATE sltune CLI11::CLI11)
target_compile_definitions(sltune_deploy_loop PRIVATE SLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(sltune_deploy_loop PRIVATE ${SLTUNE_WARNINGS})
set_target_properties(sltune_deploy_loop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(benchmark QUIET)
if(benchmark_FOUND AND NOT SLTUNE_SANITIZE)  # timings of a sanitizer build mean nothing
  add_executable(sltune_bench bench/rollout_bench.cpp)
  target_link_libraries(sltune_bench PRIVATE sltune benchmark::benchmark)
  target_compile_definitions(sltune_bench PRIVATE SLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(sltune_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

if(SLTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(sltune_python)
  add_subdirectory(python)
endif()
