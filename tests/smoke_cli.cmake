# The keypose executable itself, as a separate process, on the committed fixtures: exit codes
# 0, 1, 2 and 3 and what it prints (tests/cli/smoke_test.cpp runs the same commands in-process and
# checks the numbers). Run by CTest as smoke_cli:
#   cmake -DKEYPOSE=path/to/keypose -DFIXTURES=tests/fixtures -DWORK_DIR=scratch -P smoke_cli.cmake
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(failures 0)

# expect(NAME EXIT_CODE STREAM REGEX COMMAND...): runs keypose COMMAND..., checks its exit code
# and that STREAM (stdout or stderr) matches REGEX.
function(expect name code stream regex)
  execute_process(COMMAND ${KEYPOSE} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(stream STREQUAL "stdout")
    set(text "${out}")
  else()
    set(text "${err}")
  endif()
  if(NOT rc EQUAL code OR NOT text MATCHES "${regex}")
    message("FAIL ${name}: exit ${rc} (want ${code}); ${stream} does not match \"${regex}\"\n"
            "stdout: ${out}\nstderr: ${err}")
    math(EXPR n "${failures} + 1")
    set(failures ${n} PARENT_SCOPE)
  else()
    message("ok   ${name}")
  endif()
endfunction()

expect(info 0 stdout "frames: +9\n" info ${FIXTURES}/bvh/canonical.bvh)
expect(info_amc 0 stdout "frames: +5\n" info ${FIXTURES}/asf_amc/tiny_01.amc)
expect(info_damaged 2 stderr "keypose: error: [^\n]*truncated\\.bvh:33:1: " info
       ${FIXTURES}/damaged/truncated.bvh)
expect(usage_error 1 stderr "." extract ${FIXTURES}/bvh/canonical.bvh --alpha 1.5)
expect(extract_csv 0 stdout "" extract ${FIXTURES}/bvh/canonical.bvh --method uniform --keys 3
       --csv ${WORK_DIR}/keys.csv)
if(EXISTS ${WORK_DIR}/keys.csv)
  file(READ ${WORK_DIR}/keys.csv csv)
  if(NOT csv MATCHES "^key,frame,time_s\r?\n0,0,0[^\n]*\n1,4,[^\n]*\n2,8,")
    message("FAIL extract_csv: keys.csv is\n${csv}")
    math(EXPR failures "${failures} + 1")
  endif()
endif()
expect(output_failure 3 stderr "keypose: error: " extract ${FIXTURES}/bvh/canonical.bvh --json
       -o ${WORK_DIR}/no/such/folder/out.json)
expect(convert 0 stdout "5 frames, 3 joints, 12 channels, 120 fps" convert ${FIXTURES}/asf_amc/tiny_01.amc
       ${WORK_DIR}/tiny.bvh)
expect(batch_damaged 2 stderr "bad_number\\.bvh:28:3: " batch ${FIXTURES}/damaged -o ${WORK_DIR}/batch
       --skeleton ${FIXTURES}/asf_amc/tiny.asf)

if(failures)
  message(FATAL_ERROR "${failures} smoke CLI checks failed")
endif()
message("smoke CLI: all checks passed")
