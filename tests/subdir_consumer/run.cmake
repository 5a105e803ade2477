# Configures tests/subdir_consumer, a parent project that uses add_subdirectory(keypose), and
# checks what it inherits: keypose::keypose to link (shown by the build's own link command, without
# compiling the library a second time), but none of keypose's tests, benchmarks, Python module or
# install rules (installing the parent installs nothing).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/subdir_consumer -B ${WORK_DIR}/build
                        -G Ninja -DKEYPOSE_SOURCE_DIR=${SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "configure of the subdirectory consumer failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build --target help
                OUTPUT_VARIABLE targets RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "listing the subdirectory consumer's targets failed")
endif()
foreach(unwanted api_arguments_test smoke_test pipeline_bench _keypose)
  string(FIND "${targets}" "${unwanted}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the parent project inherited keypose's target ${unwanted}")
  endif()
endforeach()
foreach(wanted "subdir_consumer" "keypose:" "keypose_render:")
  string(FIND "${targets}" "${wanted}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the parent project has no target ${wanted}")
  endif()
endforeach()
# The link command of the parent's program names keypose's library (ninja -t commands prints the
# build's commands without running them).
execute_process(COMMAND ninja -C ${WORK_DIR}/build -t commands subdir_consumer
                OUTPUT_VARIABLE commands RESULT_VARIABLE rc)
if(rc OR NOT commands MATCHES "-o subdir_consumer[^\n]*keypose/libkeypose\\.a")
  message(FATAL_ERROR "the parent's program does not link keypose/libkeypose.a:\n${commands}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --install ${WORK_DIR}/build --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "install of the parent failed: ${out}${err}")
endif()
file(GLOB_RECURSE installed ${WORK_DIR}/prefix/*)
if(installed)
  message(FATAL_ERROR "installing the parent installed keypose's files: ${installed}")
endif()
message("subdirectory consumer ok")
