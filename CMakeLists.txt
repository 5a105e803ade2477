cmake_minimum_required(VERSION 3.25)
project(keypose VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Key frame extraction for human motion capture (BVH, ASF/AMC, FBX, glTF, Collada)")

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Tests, benchmarks and install rules default on only when keypose is the top-level project, so
# that a parent project which uses add_subdirectory(keypose) gets the libraries without keypose's
# tests or install rules (as fmt does with FMT_MASTER_PROJECT). Each can be forced either way.
option(KEYPOSE_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(KEYPOSE_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(KEYPOSE_INSTALL "Generate keypose's install rules and package config" ${PROJECT_IS_TOP_LEVEL})
option(KEYPOSE_WERROR "Treat warnings as errors" OFF)
option(KEYPOSE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(KEYPOSE_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang: CXX=clang++-19)" OFF)

include(GNUInstallDirs)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# The library runs threads of its own (batch, t-SNE, the optimal and exact-budget searches).
find_package(Threads REQUIRED)
# FBX, glTF and Collada input (src/io/scene_reader.cpp): Debian libassimp-dev, a hard dependency
# (scripts/setup.sh installs it).
find_package(assimp CONFIG REQUIRED)
# zlib: the scene checks inflate FBX's compressed key arrays before assimp sees them (assimp
# itself depends on it, so Debian's libassimp-dev brings zlib1g-dev).
find_package(ZLIB REQUIRED)

add_library(keypose_warnings INTERFACE)
target_compile_options(keypose_warnings INTERFACE -Wall -Wextra -Wpedantic -Wconversion -Wshadow
                       $<$<BOOL:${KEYPOSE_WERROR}>:-Werror>)
# KEYPOSE_SANITIZE: the code under test (the libraries, the command line) is compiled with ASan +
# UBSan through keypose_sanitize; the test harness in tests/ gets ASan alone (keypose_test_support),
# and every executable links both runtimes. UBSan on the harness's gtest macros made a test file
# compile 1.5x slower (smoke_test.cpp: 14.3 s against 9.4 s of CPU at -O0 with -fsanitize=undefined,
# 11.6 s with -fsanitize=address) and checks no keypose code.
# The stages' private headers, included by stage path ("core/text.h", "select/exact_budget.h"):
# the libraries, the command line, tests, benchmarks and fuzzers that reach inside see src/; an
# installed keypose exposes include/ alone.
add_library(keypose_stage_headers INTERFACE)
target_include_directories(keypose_stage_headers INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
add_library(keypose_sanitize INTERFACE)
if(KEYPOSE_SANITIZE)
  target_compile_options(keypose_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The core library: every stage from reading to metrics. No drawing code (see src/render).
# Explicit lists, one file per line, sorted: a new file is added here (no globs, so CMake knows
# the sources without rescanning and a stray file is not compiled).
set(KEYPOSE_CORE_SOURCES
  src/batch/batch.cpp
  src/batch/batch_job.cpp
  src/batch/batch_summary.cpp
  src/core/error.cpp
  src/core/field_names.cpp
  src/core/motion.cpp
  src/core/name_text.cpp
  src/core/thread_pool.cpp
  src/core/tpose.cpp
  src/core/units.cpp
  src/core/workspace.cpp
  src/features/features.cpp
  src/io/amc_reader.cpp
  src/io/asf_motion.cpp
  src/io/asf_reader.cpp
  src/io/bvh_reader.cpp
  src/io/bvh_writer.cpp
  src/io/file_io.cpp
  src/io/gltf_writer.cpp
  src/io/load.cpp
  src/io/scene_guard.cpp
  src/io/scene_reader.cpp
  src/kinematics/fk_lanes.cpp
  src/kinematics/fk_lanes_exact.cpp
  src/kinematics/forward_kinematics.cpp
  src/kinematics/rotation.cpp
  src/metrics/paper_error.cpp
  src/metrics/contacts.cpp
  src/metrics/joint_promise.cpp
  src/metrics/position_error.cpp
  src/reconstruct/reconstruct.cpp
  src/results/compare.cpp
  src/results/result_json.cpp
  src/budget/error_budget.cpp
  src/budget/exact_budget.cpp
  src/pipeline/extract_settings.cpp
  src/pipeline/pipeline.cpp
  src/select/afsa.cpp
  src/select/common/key_budget.cpp
  src/select/common/lloyd.cpp
  src/select/common/pca.cpp
  src/select/common/slack_bound.cpp
  src/select/cosine.cpp
  src/select/curve.cpp
  src/select/greedy.cpp
  src/select/kmeans.cpp
  src/select/optimal.cpp
  src/select/optimal_position.cpp
  src/select/qpso.cpp
  src/select/registry.cpp
  src/select/saliency.cpp
  src/select/tsne.cpp
  src/select/uniform.cpp
)
add_library(keypose ${KEYPOSE_CORE_SOURCES})
add_library(keypose::keypose ALIAS keypose)
# keypose/version.h from project(VERSION): the one place the version is written.
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/keypose/version.h @ONLY)
target_include_directories(keypose PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(keypose PUBLIC cxx_std_23)
target_link_libraries(keypose PUBLIC Threads::Threads
                      PRIVATE fmt::fmt assimp::assimp ZLIB::ZLIB $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                      $<BUILD_INTERFACE:keypose_warnings> $<BUILD_INTERFACE:keypose_sanitize>
                      $<BUILD_INTERFACE:keypose_stage_headers>)
set_target_properties(keypose PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The forward kinematics lanes may fuse a * b + c into one FMA where the CPU has it (the
# x86-64-v3 and -v4 clones of forward_kinematics_lanes): fewer instructions and one rounding
# instead of two; baseline x86-64 has no FMA, so its code is unchanged. The lanes' file alone:
# the scalar rotations and forward kinematics (rotation.cpp, forward_kinematics.cpp) are the
# reference math and are never contracted, also where FMA is always on (aarch64,
# -march=x86-64-v3), and neither is fk_lanes_exact.cpp, the same lanes with the scalar numbers to
# the bit (for the foot contacts). That takes -ffp-contract=off: GCC contracts by default in C++ (fast, also
# with -std=c++23; GCC 12 puts one vfmadd in `a * b + c` at -march=x86-64-v3) and Clang within
# an expression (on).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/kinematics/fk_lanes.cpp PROPERTIES
                              COMPILE_OPTIONS -ffp-contract=fast)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/kinematics/rotation.cpp
                              ${PROJECT_SOURCE_DIR}/src/kinematics/forward_kinematics.cpp
                              ${PROJECT_SOURCE_DIR}/src/kinematics/fk_lanes_exact.cpp PROPERTIES
                              COMPILE_OPTIONS -ffp-contract=off)
  # The optimal position search takes the square roots of its lanes' distances (lane_costs) in
  # vector instructions; with errno semantics each would be a scalar call guard.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/select/optimal_position.cpp PROPERTIES
                              COMPILE_OPTIONS -fno-math-errno)
endif()

# Figures and the HTML report.
set(KEYPOSE_RENDER_SOURCES
  src/render/gltf_export.cpp
  src/render/key_strip.cpp
  src/render/plots.cpp
  src/render/png.cpp
  src/render/pose_track.cpp
  src/render/report.cpp
  src/render/report_content.cpp
  src/render/report_gltf.cpp
  src/render/similarity_curve.cpp
  src/render/svg_text.cpp
  src/render/up_axis.cpp
)
add_library(keypose_render STATIC ${KEYPOSE_RENDER_SOURCES})
add_library(keypose::keypose_render ALIAS keypose_render)
target_link_libraries(keypose_render PUBLIC keypose PRIVATE fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                      $<BUILD_INTERFACE:keypose_warnings> $<BUILD_INTERFACE:keypose_sanitize>
                      $<BUILD_INTERFACE:keypose_stage_headers>)
include(${PROJECT_SOURCE_DIR}/cmake/embed.cmake)  # the report's JS and CSS, embedded

# The command line, as a library so tests can run it in-process.
set(KEYPOSE_CLI_SOURCES
  src/cli/cli.cpp
  src/cli/cmd_batch.cpp
  src/cli/cmd_compare.cpp
  src/cli/cmd_convert.cpp
  src/cli/cmd_extract.cpp
  src/cli/cmd_info.cpp
  src/cli/cmd_render.cpp
  src/cli/cmd_report.cpp
  src/cli/cmd_similarity.cpp
  src/cli/extract_common.cpp
  src/cli/file_frames.cpp
  src/cli/input_guard.cpp
  src/cli/interrupt.cpp
  src/cli/option_checks.cpp
  src/cli/output_paths.cpp
  src/cli/progress.cpp
  src/cli/up_option.cpp
)
add_library(keypose_cli STATIC ${KEYPOSE_CLI_SOURCES})
target_include_directories(keypose_cli PUBLIC ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(keypose_cli PUBLIC keypose PRIVATE keypose_render fmt::fmt
                      nlohmann_json::nlohmann_json CLI11::CLI11 keypose_warnings keypose_sanitize
                      keypose_stage_headers)
# Under the sanitizers the CLI layer compiles without optimisation: it parses options and prints,
# the work is the library's (still -O1). Measured on cmd_extract.cpp: 65 s at -O1, 39 s at -O0
# (CLI11 and nlohmann_json templates; the CLI was a quarter of the sanitizer build).
if(KEYPOSE_SANITIZE)
  target_compile_options(keypose_cli PRIVATE -O0)
endif()

add_executable(keypose_app apps/keypose/main.cpp)
set_target_properties(keypose_app PROPERTIES OUTPUT_NAME keypose)
target_link_libraries(keypose_app PRIVATE keypose_cli keypose_warnings keypose_sanitize)

# Every library whose headers are installed is installed and exported (render.h and report.h are
# keypose_render's).
if(KEYPOSE_INSTALL)
  install(TARGETS keypose keypose_render EXPORT keyposeTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(TARGETS keypose_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/keypose DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${PROJECT_BINARY_DIR}/generated/keypose/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/keypose)
  install(EXPORT keyposeTargets NAMESPACE keypose:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/keypose)
  include(CMakePackageConfigHelpers)
  configure_package_config_file(cmake/keyposeConfig.cmake.in
    ${PROJECT_BINARY_DIR}/keyposeConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/keypose)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/keyposeConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/keyposeConfig.cmake ${PROJECT_BINARY_DIR}/keyposeConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/keypose)
endif()

if(KEYPOSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KEYPOSE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# `import keypose` (docs/python.md); built when pybind11, Python 3 and numpy are found. Off under
# the sanitizers: the interpreter that would load the module is not instrumented.
# Off by default in a parent project, as the tests are.
if(KEYPOSE_SANITIZE)
  option(KEYPOSE_BUILD_PYTHON "Build the Python module (python/)" OFF)
else()
  option(KEYPOSE_BUILD_PYTHON "Build the Python module (python/)" ${PROJECT_IS_TOP_LEVEL})
endif()
if(KEYPOSE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(KEYPOSE_FUZZ)
  add_subdirectory(fuzz)
endif()
