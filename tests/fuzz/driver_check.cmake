# Checks of the fuzz driver itself (ctest fuzz_driver): run with
#   cmake -DDRIVERS=<fuzz_<target> binaries, separated by |> -DOUT=<dir> -P driver_check.cmake
# 1. Determinism, for every target: two runs on one seed print the same inputs hash, another
#    seed a different one (a seed built from a clock-stamped message would fail here).
# 2. The per-input time guard, on the first target: with a limit no input can meet, the first
#    input is a finding — exit status 3 and the input written to OUT.
function(run_hash driver seed out_var)
  execute_process(COMMAND ${driver} --seed ${seed} --runs 1000 --out ${OUT}
                  OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${driver} seed ${seed}: exit ${rc}: ${out}")
  endif()
  string(REGEX MATCH "inputs hash [0-9a-f]+" hash "${out}")
  if(hash STREQUAL "")
    message(FATAL_ERROR "${driver} seed ${seed}: no inputs hash in: ${out}")
  endif()
  set(${out_var} "${hash}" PARENT_SCOPE)
endfunction()

string(REPLACE "|" ";" drivers "${DRIVERS}")
foreach(driver IN LISTS drivers)
  run_hash(${driver} 7 first)
  run_hash(${driver} 7 second)
  run_hash(${driver} 8 other)
  if(NOT first STREQUAL second)
    message(FATAL_ERROR "${driver}: seed 7 twice: ${first} then ${second}")
  endif()
  if(first STREQUAL other)
    message(FATAL_ERROR "${driver}: seeds 7 and 8 generated the same inputs (${first})")
  endif()
endforeach()
list(GET drivers 0 DRIVER)

file(REMOVE ${OUT}/fuzz-guard-check)
execute_process(COMMAND ${DRIVER} --seed 1 --runs 10 --timeout-s 1e-9 --out ${OUT}/fuzz-guard-check
                ERROR_VARIABLE err RESULT_VARIABLE rc)
file(GLOB written ${OUT}/fuzz-guard-check/*-input0.bin)
if(NOT rc EQUAL 3 OR NOT err MATCHES "longer than the time limit" OR written STREQUAL "")
  message(FATAL_ERROR "time guard: exit ${rc}, written '${written}', stderr: ${err}")
endif()
list(LENGTH drivers n)
message(STATUS "driver: ${n} targets deterministic, time guard reports a slow input")
