# The Python package `keypose` (docs/python.md): a pybind11 module _keypose next to the pure-Python
# part (python/keypose/*.py), staged in the build folder as an importable package so the tests run
# without installing, and installed with `cmake --install BUILD --component python`.

# The module is built for one interpreter: Debian's /usr/bin/python3 unless Python3_EXECUTABLE says
# otherwise (a pyenv or conda python3 first on PATH would not have Debian's numpy and dask).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the Python module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG)
if(NOT (Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND))
  message(STATUS "keypose: Python module not built (needs pybind11-dev, python3-dev, python3-numpy)")
  return()
endif()

set(KEYPOSE_PY_STAGE ${CMAKE_CURRENT_BINARY_DIR}/keypose)  # importable: PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}

pybind11_add_module(_keypose NO_EXTRAS src/module.cpp)
target_link_libraries(_keypose PRIVATE keypose keypose_render fmt::fmt
                      nlohmann_json::nlohmann_json keypose_warnings)
set_target_properties(keypose_render PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the module
set_target_properties(_keypose PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${KEYPOSE_PY_STAGE})

file(GLOB KEYPOSE_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/keypose/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/keypose/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/keypose/py.typed)
# Copied on every build (copy_if_different: cheap), so an edited .py is what the tests import.
add_custom_target(keypose_python ALL
                  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${KEYPOSE_PY_FILES} ${KEYPOSE_PY_STAGE}
                  DEPENDS _keypose COMMENT "Staging the keypose Python package in ${KEYPOSE_PY_STAGE}")

# Relative to --prefix: `--prefix ~/.local` lands in the user site of /usr/bin/python3.
set(KEYPOSE_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install --component python` puts the package, relative to the prefix")
if(KEYPOSE_INSTALL)
  install(TARGETS _keypose LIBRARY DESTINATION ${KEYPOSE_PYTHON_INSTALL_DIR}/keypose COMPONENT python)
  install(FILES ${KEYPOSE_PY_FILES} DESTINATION ${KEYPOSE_PYTHON_INSTALL_DIR}/keypose COMPONENT python)
endif()

if(KEYPOSE_BUILD_TESTS)
  set(KEYPOSE_PY_TEST_ENV
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "KEYPOSE_BIN=$<TARGET_FILE:keypose_app>"
      "KEYPOSE_DEFAULT_DATA_DIR=${PROJECT_SOURCE_DIR}/../shared/data" "PYTHONDONTWRITEBYTECODE=1"
      "KEYPOSE_PYTHON=${Python3_EXECUTABLE}")
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_pytest PROPERTIES ENVIRONMENT "${KEYPOSE_PY_TEST_ENV}" TIMEOUT 600)
  add_test(NAME slurm_batch
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/slurm_cluster_test.sh $<TARGET_FILE:keypose_app>
                   ${PROJECT_SOURCE_DIR}/scripts/slurm-batch.sh ${CMAKE_CURRENT_BINARY_DIR}/slurm-test)
  set_tests_properties(slurm_batch PROPERTIES ENVIRONMENT "${KEYPOSE_PY_TEST_ENV}" TIMEOUT 300
                       SKIP_REGULAR_EXPRESSION "SKIP:" RUN_SERIAL TRUE)
  # The Blender add-on (blender/keypose_blender) in Debian's Blender 3.4, headless, installed by
  # scripts/install-blender-addon.sh into a temporary BLENDER_USER_SCRIPTS (docs/blender.md).
  add_test(NAME blender_addon
           COMMAND bash ${PROJECT_SOURCE_DIR}/blender/tests/run_addon_test.sh ${PROJECT_BINARY_DIR}
                   $<TARGET_FILE:keypose_app> ${PROJECT_SOURCE_DIR}/../shared/data/cmu/02_01.bvh
                   ${PROJECT_SOURCE_DIR}/../shared/data/other/dataset-1_walk_normal_001.bvh
                   ${PROJECT_SOURCE_DIR}/../shared/fbx/02_01.glb
                   ${PROJECT_SOURCE_DIR}/../shared/fbx/02_01.fbx
                   ${PROJECT_SOURCE_DIR}/../shared/fbx/02_01_mixamo_names.fbx)
  set_tests_properties(blender_addon PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIP:"
                       PASS_REGULAR_EXPRESSION "addon test: 0 failures")
  # The reports keypose.write_report writes, opened in Debian chromium and held to the checks of
  # the CLI's reports (scripts/browser_test.sh --python); skips like browser_report.
  add_test(NAME browser_report_python
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/browser_test.sh --python ${CMAKE_CURRENT_BINARY_DIR}
                   $<TARGET_FILE:keypose_app> ${PROJECT_SOURCE_DIR}/../shared/data/cmu/02_01.bvh
                   ${CMAKE_CURRENT_BINARY_DIR}/browser_report_python)
  set_tests_properties(browser_report_python PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIP:"
                       PASS_REGULAR_EXPRESSION "browser test: all checks passed"
                       RESOURCE_LOCK keypose_browser_node_modules)
endif()
