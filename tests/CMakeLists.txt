find_package(GTest REQUIRED)
include(GoogleTest)

# Real data lives beside the checkout; KEYPOSE_DATA_DIR at run time points elsewhere.
set(KEYPOSE_DEFAULT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")

add_library(keypose_test_support INTERFACE)
target_include_directories(keypose_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(keypose_test_support INTERFACE keypose_stage_headers)
target_compile_definitions(keypose_test_support INTERFACE
  KEYPOSE_DEFAULT_DATA_DIR="${KEYPOSE_DEFAULT_DATA_DIR}"
  KEYPOSE_BINARY_PATH="$<TARGET_FILE:keypose_app>"
  KEYPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Under KEYPOSE_SANITIZE the harness is compiled with ASan (so __SANITIZE_ADDRESS__ tells a test it
# runs sanitized); UBSan is kept for the code under test (CMakeLists.txt, keypose_sanitize).
if(KEYPOSE_SANITIZE)
  target_compile_options(keypose_test_support INTERFACE -fsanitize=address -fno-omit-frame-pointer)
endif()

# One executable per stage folder (tests/io/*.cpp -> io_tests, tests/cli/*.cpp -> cli_tests, ...),
# so one stage's tests build and fail on their own; gtest_discover_tests still lists every case
# as its own CTest test, labelled with its folder (ctest -L io). Only cli_tests links the CLI
# (keypose_cli, tests/cli/cli_support.h); the stages' tests call the library. One file per line,
# sorted by folder and name; a new test file is added here.
# Measured in CPU seconds for a clean build of the test targets alone (Release, libraries built
# first, `CCACHE_DISABLE=1 /usr/bin/time -v ninja -j2 TARGETS`): one executable per file (52)
# 378 s, of which the 52 links with their test discovery 24 s (executables deleted and relinked);
# one per folder (13) 402 s, links 8 s. The 20 files the command-line cases moved into cost more
# compile time than the 39 links saved: compiling, not linking, is where test build time goes.
set(KEYPOSE_TEST_SOURCES
  batch/batch_test.cpp
  budget/exact_budget_test.cpp
  cli/cli_asf_amc_errors_test.cpp
  cli/cli_asf_amc_test.cpp
  cli/cli_batch_test.cpp
  cli/cli_bvh_errors_test.cpp
  cli/cli_bvh_writer_test.cpp
  cli/cli_cited_selectors_test.cpp
  cli/cli_compare_test.cpp
  cli/cli_contacts_test.cpp
  cli/cli_convert_test.cpp
  cli/cli_escape_test.cpp
  cli/cli_extract_test.cpp
  cli/cli_gltf_clients_test.cpp
  cli/cli_gltf_test.cpp
  cli/cli_info_test.cpp
  cli/cli_input_limits_test.cpp
  cli/cli_io_faults_test.cpp
  cli/cli_joint_promise_test.cpp
  cli/cli_messages_test.cpp
  cli/cli_names_test.cpp
  cli/cli_optimal_position_test.cpp
  cli/cli_options_test.cpp
  cli/cli_outputs_test.cpp
  cli/cli_pinned_keys_test.cpp
  cli/cli_progress_test.cpp
  cli/cli_render_test.cpp
  cli/cli_render_up_test.cpp
  cli/cli_report_test.cpp
  cli/cli_scene_reader_test.cpp
  cli/cli_signals_test.cpp
  cli/cli_synthetic_frames_test.cpp
  cli/cli_threads_test.cpp
  cli/output_safety_test.cpp
  cli/smoke_test.cpp
  core/api_arguments_test.cpp
  core/synthetic_frames_test.cpp
  core/threads_test.cpp
  core/units_test.cpp
  core/workspace_test.cpp
  features/features_test.cpp
  io/asf_amc_errors_test.cpp
  io/asf_amc_test.cpp
  io/asf_bvh_cross_test.cpp
  io/bvh_data_test.cpp
  io/bvh_errors_test.cpp
  io/bvh_quirks_test.cpp
  io/bvh_writer_test.cpp
  io/decimal_test.cpp
  io/gltf_test.cpp
  io/input_limits_test.cpp
  io/io_faults_test.cpp
  io/robustness_test.cpp
  io/scene_reader_test.cpp
  kinematics/fk_lanes_exact_test.cpp
  kinematics/kinematics_oracle_test.cpp
  kinematics/kinematics_test.cpp
  metrics/contacts_test.cpp
  metrics/joint_promise_test.cpp
  metrics/position_error_test.cpp
  pipeline/extract_settings_test.cpp
  pipeline/paper_test.cpp
  reconstruct/reconstruct_test.cpp
  render/render_test.cpp
  render/render_up_test.cpp
  render/report_test.cpp
  select/cited_selectors_test.cpp
  select/cosine_test.cpp
  select/optimal_position_test.cpp
  select/pinned_keys_test.cpp
  select/selectors_test.cpp
  select/shared_helpers_test.cpp
)
# A file that replaces a global symbol keeps an executable of its own, so that the replacement
# stays out of the other tests: bvh_errors_test.cpp replaces operator new (to see the largest
# allocation), which would hide ASan's new/delete checks from the rest of tests/io.
set(KEYPOSE_TEST_OWN_EXECUTABLE
  io/bvh_errors_test.cpp
)
set(KEYPOSE_TEST_EXECUTABLES)
foreach(source ${KEYPOSE_TEST_SOURCES})
  get_filename_component(folder ${source} DIRECTORY)
  if(source IN_LIST KEYPOSE_TEST_OWN_EXECUTABLE)
    get_filename_component(name ${source} NAME_WE)
  else()
    set(name ${folder}_tests)
  endif()
  if(NOT name IN_LIST KEYPOSE_TEST_EXECUTABLES)
    list(APPEND KEYPOSE_TEST_EXECUTABLES ${name})
    set(KEYPOSE_TEST_FOLDER_${name} ${folder})
  endif()
  list(APPEND KEYPOSE_TEST_FILES_${name} ${source})
endforeach()
# The test files are harness: they compile without optimisation in every build, while the
# library and the CLI under test compile as shipped (-O3 in Release, -O1 under the sanitizers).
# Measured on batch_test.cpp: 40 s at -O3 against 19 s at -O0, and 76 s against 38 s under
# ASan + UBSan; the time is code generation, so precompiling the common headers saved nothing.
# Each executable compiles as a unity build: its files are #included KEYPOSE_TEST_UNITY_BATCH at a
# time into one translation unit, so gtest's, fmt's and nlohmann_json's headers and their inline
# code are compiled once per batch, not once per file. Helpers that files share live in the
# folder's <folder>_support.h (and tests/test_support.h for every folder), never copied into an
# anonymous namespace twice: in one translation unit two copies collide. Measured like the figures
# above (ci preset, CCACHE_DISABLE=1, ninja -j2 on the 13 test targets, user + sys; the machine
# shared, load 3 to 12): one translation unit per file 457 s and 406 s, batches of 8 (18 units)
# 166 s and 138 s; wall 9 min 15 s against 2 min 20 s at a load of about 4 to 5. Batches of 8
# keep the largest unit (8 tests/cli files) near 0.7 GB of compiler memory; other sizes are not
# measured. The sanitizer build (scripts/sanitize.sh) is a unity build too: its build and tests took
# 310 s + 179 s with nothing else running, against 659 s in session 14's last CI run.
set(KEYPOSE_TEST_UNITY_BATCH 8 CACHE STRING "test files per unity translation unit (0: all of a folder)")
foreach(name ${KEYPOSE_TEST_EXECUTABLES})
  add_executable(${name} ${KEYPOSE_TEST_FILES_${name}})
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${KEYPOSE_TEST_UNITY_BATCH})
  target_compile_options(${name} PRIVATE -O0)
  target_link_libraries(${name} PRIVATE keypose keypose_test_support GTest::gtest_main fmt::fmt
                        nlohmann_json::nlohmann_json keypose_warnings)
  add_dependencies(${name} keypose_app)  # tests that run the executable itself
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS ${KEYPOSE_TEST_FOLDER_${name}})
endforeach()
target_link_libraries(cli_tests PRIVATE keypose_cli keypose_render)
target_link_libraries(render_tests PRIVATE keypose_render)
target_link_libraries(core_tests PRIVATE keypose_render)  # api_arguments_test: the render API too

# The scene tests build hostile FBX files with compressed arrays, and ASCII FBX with assimp's exporter.
find_package(ZLIB REQUIRED)
target_link_libraries(io_tests PRIVATE ZLIB::ZLIB assimp::assimp)
target_link_libraries(cli_tests PRIVATE ZLIB::ZLIB)

# assimp (Debian libassimp-dev) is a test-only oracle for forward kinematics; without it the
# oracle test still builds and skips with a message.
find_package(assimp CONFIG QUIET)
if(TARGET assimp::assimp)
  target_link_libraries(kinematics_tests PRIVATE assimp::assimp)
  # For the whole executable, not the one file: a file with its own definitions leaves the unity build.
  target_compile_definitions(kinematics_tests PRIVATE KEYPOSE_HAVE_ASSIMP=1)
endif()

# The executable on the committed fixtures (no ../shared/data needed): exit codes and output.
add_test(NAME smoke_cli
         COMMAND ${CMAKE_COMMAND} -DKEYPOSE=$<TARGET_FILE:keypose_app> -DFIXTURES=${CMAKE_CURRENT_SOURCE_DIR}/fixtures
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/smoke_cli -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_cli.cmake)
set_tests_properties(smoke_cli PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "smoke CLI: all checks passed")

# find_package(keypose) from an installed tree works in a consumer project (needs the install
# rules, on by default at the top level).
if(KEYPOSE_INSTALL)
  add_test(NAME install_consumer
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION "consumer read 2 frames.*example ok")
endif()
# A parent project that uses add_subdirectory(keypose) gets the libraries, not keypose's tests,
# benchmarks or install rules (tests/subdir_consumer/run.cmake: configure, a dry-run build of its
# program against keypose::keypose, and an install of the parent that must install nothing).
add_test(NAME subdirectory_consumer
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/subdir_consumer
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/subdir_consumer/run.cmake)
set_tests_properties(subdirectory_consumer PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "subdirectory consumer ok")

# The HTML report in a real browser (Debian chromium, playwright-core from npm): see
# scripts/browser_test.sh. Skips (with "SKIP:") when node, npm, chromium or the data are missing.
add_test(NAME browser_report
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/browser_test.sh $<TARGET_FILE:keypose_app>
                 ${KEYPOSE_DEFAULT_DATA_DIR}/cmu/02_01.bvh ${CMAKE_CURRENT_BINARY_DIR}/browser_report)
set_tests_properties(browser_report PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIP:"
                     PASS_REGULAR_EXPRESSION "browser test: all checks passed")
# The same checks in Debian firefox-esr (puppeteer-core over WebDriver BiDi); skips likewise
# when firefox-esr is missing.
add_test(NAME browser_report_firefox
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/browser_test.sh --browser firefox
                 $<TARGET_FILE:keypose_app> ${KEYPOSE_DEFAULT_DATA_DIR}/cmu/02_01.bvh
                 ${CMAKE_CURRENT_BINARY_DIR}/browser_report_firefox)
set_tests_properties(browser_report_firefox PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIP:"
                     PASS_REGULAR_EXPRESSION "browser test: all checks passed")
# Both run `npm ci` in tests/browser on a fresh checkout; npm ci empties node_modules first, so
# two at once break each other (seen on a fresh clone with ctest -j2): one at a time.
set_tests_properties(browser_report browser_report_firefox PROPERTIES RESOURCE_LOCK keypose_browser_node_modules)
