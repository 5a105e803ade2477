find_package(benchmark REQUIRED)
# One file per line, sorted; a new benchmark is added here.
set(KEYPOSE_BENCH_SOURCES
  cited_bench.cpp
  contacts_bench.cpp
  exact_budget_bench.cpp
  fk_bench.cpp
  gltf_bench.cpp
  measure_rebuilt.cpp
  pipeline_bench.cpp
  read_bench.cpp
  scene_bench.cpp
  tsne_bench.cpp
)
foreach(source ${KEYPOSE_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE keypose keypose_stage_headers benchmark::benchmark fmt::fmt keypose_warnings)
  target_compile_definitions(${name} PRIVATE KEYPOSE_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endforeach()
# scene_bench compares read_scene with assimp's own load, and makes its FBX with Blender.
if(TARGET scene_bench)
  target_link_libraries(scene_bench PRIVATE assimp::assimp)
  target_compile_definitions(scene_bench PRIVATE KEYPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
