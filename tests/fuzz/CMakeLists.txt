# Fuzz targets (tests/fuzz/*_fuzz.cc, libFuzzer entry points) and the deterministic driver that
# runs them in a normal build (driver.cc). One binary per target, fuzz_<name>:
#  - normal build: the target + driver.cc; ctest runs each on seed 1 (label `fuzz`, ~20,000
#    inputs in all), `make fuzz` runs 10^6 inputs across them;
#  - REGRASP_LIBFUZZER=ON (clang): fuzz_<name> is the libFuzzer binary, and fuzz_<name>_driver
#    the driver (ASan + UBSan like everything else then), which ctest runs and which writes the
#    libFuzzer corpus (--write-corpus DIR).
set(REGRASP_FUZZ_FINDINGS ${PROJECT_BINARY_DIR}/fuzz-findings)

function(regrasp_fuzz_target name)
  cmake_parse_arguments(ARG "" "RUNS" "SOURCES;DEPS" ${ARGN})
  set(sources ${name}_fuzz.cc fuzz_support.cc ${ARG_SOURCES})
  if(REGRASP_LIBFUZZER)
    add_executable(fuzz_${name} ${sources})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(driver fuzz_${name}_driver)
    set(binaries fuzz_${name} ${driver})
  else()
    set(driver fuzz_${name})
    set(binaries ${driver})
  endif()
  add_executable(${driver} ${sources} driver.cc)
  foreach(binary IN LISTS binaries)
    target_link_libraries(${binary} PRIVATE ${ARG_DEPS})
    target_include_directories(${binary} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${binary} PRIVATE REGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  # A finding fails the test; the per-input watchdog (10 s) ends a hang, TIMEOUT is the backstop.
  add_test(NAME fuzz_${name}
           COMMAND ${driver} --seed 1 --runs ${ARG_RUNS} --out ${REGRASP_FUZZ_FINDINGS})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 120)
endfunction()

set(plan_seeds seed_plans.cc)
set(message_seeds seed_plans.cc message_fuzz.cc)
set(message_deps regrasp::bus regrasp::formats regrasp::lcmtypes lcm)

# Runs per target on seed 1 (the seeds first, then mutations): about 20,000 in all, sized so that
# each test takes a few seconds in a Release build.
regrasp_fuzz_target(scene RUNS 1500 DEPS regrasp::formats)
regrasp_fuzz_target(experiment RUNS 2500 DEPS regrasp::formats_reach)
regrasp_fuzz_target(study RUNS 2000 DEPS regrasp::formats_reach)
regrasp_fuzz_target(plan_json RUNS 2000 SOURCES ${plan_seeds} DEPS regrasp::formats)
regrasp_fuzz_target(plan_request RUNS 2000 SOURCES ${message_seeds} DEPS ${message_deps})
regrasp_fuzz_target(cancel RUNS 2000 SOURCES ${message_seeds} DEPS ${message_deps})
regrasp_fuzz_target(plan_status RUNS 2000 SOURCES ${message_seeds} DEPS ${message_deps})
regrasp_fuzz_target(plan_node RUNS 2000 SOURCES ${message_seeds} DEPS ${message_deps})
regrasp_fuzz_target(trajectory RUNS 2000 SOURCES ${message_seeds} DEPS ${message_deps})
regrasp_fuzz_target(evo_progress RUNS 2000 DEPS regrasp::bus_reach regrasp::lcmtypes lcm)

# The driver itself: deterministic per seed on every target, and the per-input time guard
# reports (on the fastest target); a few seconds.
set(checked_drivers)
foreach(target plan_json scene experiment study plan_request cancel plan_status plan_node trajectory
               evo_progress)
  if(REGRASP_LIBFUZZER)
    list(APPEND checked_drivers $<TARGET_FILE:fuzz_${target}_driver>)
  else()
    list(APPEND checked_drivers $<TARGET_FILE:fuzz_${target}>)
  endif()
endforeach()
list(JOIN checked_drivers "|" checked_drivers)
add_test(NAME fuzz_driver
         COMMAND ${CMAKE_COMMAND} "-DDRIVERS=${checked_drivers}"
                 -DOUT=${REGRASP_FUZZ_FINDINGS}/driver-check -P ${CMAKE_CURRENT_SOURCE_DIR}/driver_check.cmake)
set_tests_properties(fuzz_driver PROPERTIES LABELS fuzz TIMEOUT 300)
