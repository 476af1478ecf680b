# run_fuzz.cmake: builds and runs the libFuzzer target at test time (ctest), so the project itself can be
# built with any compiler. Invoked as
#   cmake -DMODE=build|run|canary -DCLANG=... -DOUT_DIR=... [-DSOURCES=a;b -DINCLUDES=x;y -DHEADER_DIRS=z]
#         [-DSECONDS=10] -P run_fuzz.cmake
# Fails (non-zero exit) when the compile fails, when the fuzzer finds a crash, a sanitizer report, a
# timeout or a trapped invariant, and, in canary mode, when a known crash is NOT reported.
cmake_minimum_required(VERSION 3.25)
set(_bin ${OUT_DIR}/window_fuzz)
if(MODE STREQUAL "build")
  file(MAKE_DIRECTORY ${OUT_DIR})
  # Up to date when the binary is newer than every source, header and this script: ctest re-runs are fast.
  set(_inputs ${SOURCES} ${CMAKE_CURRENT_LIST_FILE})
  foreach(_d IN LISTS HEADER_DIRS)
    file(GLOB_RECURSE _h ${_d}/*.hpp)
    list(APPEND _inputs ${_h})
  endforeach()
  set(_stale FALSE)
  foreach(_f IN LISTS _inputs)
    if(NOT EXISTS ${_bin} OR ${_f} IS_NEWER_THAN ${_bin})
      set(_stale TRUE)
    endif()
  endforeach()
  if(NOT _stale)
    message(STATUS "fuzz target up to date")
    return()
  endif()
  set(_inc)
  foreach(_d IN LISTS INCLUDES)
    list(APPEND _inc -I${_d})
  endforeach()
  set(_flags -std=c++20 -O1 -gline-tables-only -fsanitize=fuzzer,address,undefined
             -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # One compiler per source, all at once (execute_process runs its COMMANDs concurrently), then link.
  set(_commands)
  set(_objects)
  foreach(_src IN LISTS SOURCES)
    get_filename_component(_name ${_src} NAME_WE)
    list(APPEND _objects ${OUT_DIR}/${_name}.o)
    list(APPEND _commands COMMAND ${CLANG} ${_flags} ${_inc} -c ${_src} -o ${OUT_DIR}/${_name}.o)
  endforeach()
  file(REMOVE ${_bin} ${_objects})
  execute_process(${_commands} RESULTS_VARIABLE _results)
  foreach(_rc IN LISTS _results)
    if(NOT _rc EQUAL 0)
      message(FATAL_ERROR "compiling the fuzz target failed (${_results})")
    endif()
  endforeach()
  execute_process(COMMAND ${CLANG} ${_flags} ${_objects} -o ${_bin} RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "linking the fuzz target failed (${_rc})")
  endif()
elseif(MODE STREQUAL "run")
  set(_corpus ${OUT_DIR}/corpus)
  file(REMOVE_RECURSE ${_corpus})  # start from nothing each time: -seed makes the run reproducible
  file(MAKE_DIRECTORY ${_corpus})
  execute_process(
    COMMAND ${_bin} -seed=1 -max_total_time=${SECONDS} -max_len=8192 -timeout=10 -rss_limit_mb=2048
            -print_final_stats=1 -artifact_prefix=${OUT_DIR}/ ${_corpus}
    RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "the fuzzer found a failure (exit ${_rc}); the input is in ${OUT_DIR}/")
  endif()
elseif(MODE STREQUAL "canary")
  # A deterministic crashing input, run as a regular input file with the canary switched on.
  set(_input ${OUT_DIR}/canary_input)
  file(WRITE ${_input} "X canary")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PHM_FUZZ_CANARY=1 ${_bin} ${_input}
                  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(_rc EQUAL 0)
    message(FATAL_ERROR "the canary crash was not reported: the fuzz test could not fail")
  endif()
  string(FIND "${_err}" "heap-buffer-overflow" _found)
  if(_found EQUAL -1)
    message(FATAL_ERROR "the canary failed without an AddressSanitizer report:\n${_err}")
  endif()
  message(STATUS "canary crash reported as expected (exit ${_rc})")
else()
  message(FATAL_ERROR "unknown MODE '${MODE}'")
endif()
