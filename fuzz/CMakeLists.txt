# libFuzzer targets: one executable per fuzz/*_fuzz.cpp, built with ASan + UBSan.
# Configure separately with clang (libFuzzer is clang-only; clang 14 cannot compile libstdc++
# 12's <expected>, clang 19 can):
#   CXX=clang++-19 cmake -S . -B build-fuzz -G Ninja -DKEYPOSE_FUZZ=ON \
#       -DKEYPOSE_BUILD_TESTS=OFF -DKEYPOSE_BUILD_BENCH=OFF
# scripts/fuzz.sh does this, seeds a scratch corpus from ../shared/data and runs every target.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "KEYPOSE_FUZZ needs clang (libFuzzer); configure with CXX=clang++-19. "
                  "Fuzz targets are not built.")
  return()
endif()

set(KEYPOSE_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)

# The readers and what they stand on (core + io), compiled again with coverage instrumentation
# so that libFuzzer sees inside them. Only these, not the whole library, to keep the build that
# CI does before fuzzing short.
# One file per line, sorted: the .cpp files of src/core and src/io that the readers link (the
# workspace their buffers may come from included), and the kinematics the scene reader turns
# rotations with.
set(KEYPOSE_FUZZ_READER_SOURCES
  ${PROJECT_SOURCE_DIR}/src/core/error.cpp
  ${PROJECT_SOURCE_DIR}/src/core/motion.cpp
  ${PROJECT_SOURCE_DIR}/src/core/tpose.cpp
  ${PROJECT_SOURCE_DIR}/src/core/workspace.cpp
  ${PROJECT_SOURCE_DIR}/src/io/amc_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/asf_motion.cpp
  ${PROJECT_SOURCE_DIR}/src/io/asf_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/bvh_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/bvh_writer.cpp
  ${PROJECT_SOURCE_DIR}/src/io/file_io.cpp
  ${PROJECT_SOURCE_DIR}/src/io/load.cpp
  ${PROJECT_SOURCE_DIR}/src/io/scene_guard.cpp
  ${PROJECT_SOURCE_DIR}/src/io/scene_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/kinematics/fk_lanes.cpp
  ${PROJECT_SOURCE_DIR}/src/kinematics/forward_kinematics.cpp
  ${PROJECT_SOURCE_DIR}/src/kinematics/rotation.cpp
)
add_library(keypose_fuzz_readers STATIC ${KEYPOSE_FUZZ_READER_SOURCES})
target_include_directories(keypose_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(keypose_fuzz_readers PRIVATE -fsanitize=fuzzer-no-link ${KEYPOSE_FUZZ_SANITIZERS})
target_link_libraries(keypose_fuzz_readers PUBLIC fmt::fmt assimp::assimp ZLIB::ZLIB PRIVATE nlohmann_json::nlohmann_json keypose_warnings)

set(KEYPOSE_FUZZ_SOURCES
  asf_amc_fuzz.cpp
  bvh_fuzz.cpp
  scene_fuzz.cpp
)
foreach(source ${KEYPOSE_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${KEYPOSE_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE keypose_fuzz_readers fmt::fmt keypose_warnings)
endforeach()
