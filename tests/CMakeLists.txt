# One gtest file per public header (tests/<layer>/<header>_test.cc), one executable per layer.
function(regrasp_test_binary name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    REGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)

regrasp_test_binary(base_tests
  SOURCES
    base/check_test.cc
    base/random_test.cc
    base/utf8_test.cc
    base/number_text_test.cc
    base/files_test.cc
    base/sha256_test.cc
    base/text_test.cc
    base/version_test.cc
  DEPS regrasp::base)

regrasp_test_binary(geometry_tests
  SOURCES
    geometry/vec2_test.cc
    geometry/pose2_test.cc
    geometry/polygon_test.cc
    geometry/hand_test.cc
  DEPS regrasp::geometry)

regrasp_test_binary(contact_tests
  SOURCES
    contact/contact_test.cc
    contact/contact_finder_test.cc
    contact/reference_contacts.cc
    contact/contact_formation_test.cc
  DEPS regrasp::contact CGAL::CGAL)

regrasp_test_binary(mechanics_tests
  SOURCES
    mechanics/grasp_test.cc
    mechanics/lp_test.cc
    mechanics/wrench_test.cc
    mechanics/object_motion_test.cc
    mechanics/grasp_condition_test.cc
    mechanics/contact_forces_test.cc
    mechanics/pose_solve_test.cc
    mechanics/quasi_static_test.cc
    mechanics/contact_family_test.cc
  DEPS regrasp::mechanics)

regrasp_test_binary(planner_tests
  SOURCES
    planner/scene_test.cc
    planner/random_scene_test.cc
    planner/inspect_test.cc
    planner/cf_tree_test.cc
    planner/plan_test.cc
    planner/planner_test.cc
    planner/replay_test.cc
  DEPS regrasp::planner regrasp::formats)

regrasp_test_binary(formats_tests
  SOURCES
    formats/scene_file_test.cc
    formats/scene_writer_test.cc
    formats/report_test.cc
    formats/plan_file_test.cc
    formats/plan_stats_test.cc
    formats/csv_test.cc
    formats/svg_test.cc
    formats/grasp_svg_test.cc
    formats/experiment_file_test.cc
    formats/evolve_files_test.cc
    formats/yaml_reader_test.cc
  DEPS regrasp::formats regrasp::formats_reach nlohmann_json::nlohmann_json yaml-cpp)
# yaml_reader_test.cc checks the reader's private guard (engine/formats/src/yaml_reader.h).
target_include_directories(formats_tests PRIVATE ${PROJECT_SOURCE_DIR}/engine/formats/src)

regrasp_test_binary(bus_tests
  SOURCES
    bus/bus_test.cc
    bus/plan_messages_test.cc
    bus/lcm_codec_test.cc
    bus/evolve_messages_test.cc
    bus/tee_publisher_test.cc
    bus/wire_check_test.cc
  DEPS regrasp::bus regrasp::bus_reach regrasp::formats regrasp::lcmtypes lcm)

regrasp_test_binary(app_tests
  SOURCES
    app/daemon_test.cc
    app/batch_test.cc
    app/atlas_test.cc
    app/compare_test.cc
    app/batch_worker_test.cc
    app/plan_directory_test.cc
  DEPS regrasp::app regrasp::formats nlohmann_json::nlohmann_json regrasp::lcmtypes lcm)

regrasp_test_binary(app_reach_tests
  SOURCES
    app/evolve_run_test.cc
    app/evolve_study_test.cc
  DEPS regrasp::app_reach)

regrasp_test_binary(reach_tests
  SOURCES
    reach/experiment_test.cc
    reach/arm_world_test.cc
    reach/ctrnn_test.cc
    reach/genotype_test.cc
    reach/trial_test.cc
    reach/search_test.cc
    reach/statistics_test.cc
  DEPS regrasp::reach)

# The command line's helpers (tools/common, tools/regrasp/commands.h) and the logger's bound on
# open requests (tools/regrasp_logger/open_requests.h).
regrasp_test_binary(tools_tests
  SOURCES
    tools/progress_line_test.cc
    tools/commands_test.cc
    tools/open_requests_test.cc
    ${PROJECT_SOURCE_DIR}/tools/common/progress_line.cc
    ${PROJECT_SOURCE_DIR}/tools/regrasp_logger/open_requests.cc
    ${PROJECT_SOURCE_DIR}/tools/regrasp/commands.cc
  DEPS regrasp::app regrasp::formats CLI11::CLI11)
target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools)

# Python checks run with the project virtualenv.
# Every C++ file as .clang-format says (clang-format from tools/apt-packages.txt).
add_test(NAME clang_format COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/format_test.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py
         ${PROJECT_SOURCE_DIR})
add_test(NAME cli_inspect COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_show COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/show_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_replay COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/replay_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME invariance COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/invariance_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME plan_check_self_test COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/plan_check.py --self-test)

add_test(NAME cli_batch COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/batch_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_batch_orphans COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/batch_orphans_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
# The Slurm recipe of docs/batch.md on a single-node cluster the test starts itself (slurm-wlm and
# munge from tools/apt-packages.txt); skipped (exit 77) where Slurm cannot run. About 12 s.
add_test(NAME slurm_array COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/slurm_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_array PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 LABELS heavy)
add_test(NAME cli_compare COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/compare_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_plan COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/plan_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME scene_schema COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/scene_schema_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME gen_scenes COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_scenes_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME plot_batch COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_batch_test.py
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME cli_bus_failure COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/bus_failure_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_flags COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_flags_test.py
         $<TARGET_FILE_DIR:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_output_files COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/output_files_test.py
         $<TARGET_FILE_DIR:regrasp> ${PROJECT_SOURCE_DIR})
add_test(NAME logger COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/logger_test.py $<TARGET_FILE_DIR:regrasp-logger> ${PROJECT_SOURCE_DIR})
add_test(NAME regrasp_plot COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/regrasp_plot_test.py $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME cli_evolve COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/evolve_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME plot_reach COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_reach_test.py
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME feasibility COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/feasibility_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR})
# cmake --install of this build, a project of its own built against it (tests/testdata/consumer).
add_test(NAME install_consumer COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/install_test.py
         ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER}
         "${CMAKE_GENERATOR}" ${CMAKE_MAKE_PROGRAM})

# lcm-spy's class-path check of the Java types (lcmtypes/CMakeLists.txt builds the jar when a JDK
# is found; without one the test fails, saying so).
if(REGRASP_TYPES_JAR)
  include(UseJava)
  add_jar(regrasp_lcm_spy_check SOURCES tools/java/LcmSpyCheck.java INCLUDE_JARS ${REGRASP_LCM_JAR}
          OUTPUT_NAME lcm-spy-check OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
endif()
add_test(NAME lcm_java_types COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/lcm_java_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})

# Real LCM multicast, inside a private network namespace (unshare -n).
add_test(NAME daemon_lcm COMMAND ${REGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/daemon_test.py
         $<TARGET_FILE:regrasp> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})

# The planning-heavy end-to-end tests: hundreds of plans (corpus sweeps, every shipped scene,
# batches, figures) through code paths the unit tests also run. Under the sanitizers a plan
# takes ten times as long, so `make test-sanitize` leaves these to the Release pass.
set_tests_properties(invariance feasibility cli_plan cli_replay cli_compare cli_batch regrasp_plot
                     plot_reach plot_batch PROPERTIES LABELS heavy)
# The longest tests start first (ctest's order on a fresh build, before it has timings of its own:
# a long test started last would leave one core idle at the end). Seconds on 2 cores, Release.
set_tests_properties(invariance PROPERTIES COST 100)
set_tests_properties(regrasp_plot feasibility PROPERTIES COST 55)
set_tests_properties(cli_plan PROPERTIES COST 40)
set_tests_properties(cli_batch install_consumer PROPERTIES COST 20)

# Benchmarks (run with `make bench`, never as a test; not built under the sanitizers).
if(NOT REGRASP_SANITIZE)
  add_executable(regrasp-bench benchmarks/contact_finder_bench.cc benchmarks/mechanics_bench.cc
                 benchmarks/planner_bench.cc
                 benchmarks/scaling_bench.cc
                 benchmarks/reach_bench.cc)
  target_link_libraries(regrasp-bench PRIVATE regrasp::formats regrasp::reach benchmark::benchmark)
  target_compile_definitions(regrasp-bench PRIVATE REGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Fuzz targets and their deterministic driver (label fuzz; `make fuzz` for the long run).
add_subdirectory(fuzz)

# The Python module (tools/python, docs/python.md): tests/python (pytest, every case reported)
# against this build's regrasp executable, and the README's example. Only where the module is
# built (not in the sanitizer builds); PYTHONPATH names this build's package, whatever the venv's
# regrasp.pth points at.
if(TARGET regrasp_python)
  add_test(NAME python_module COMMAND ${REGRASP_PYTHON} -m pytest -v -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python_example COMMAND ${REGRASP_PYTHON} examples/plan_from_python.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_module python_example PROPERTIES ENVIRONMENT
    "PYTHONPATH=${REGRASP_PYTHON_PACKAGE_DIR};PYTHONDONTWRITEBYTECODE=1;REGRASP_CLI=$<TARGET_FILE:regrasp>;REGRASP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(REGRASP_PYTHON_PTH)
    # The venv imports this build's module without PYTHONPATH (regrasp.pth).
    add_test(NAME python_pth COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH ${REGRASP_PYTHON}
             ${CMAKE_CURRENT_SOURCE_DIR}/python/import_check.py ${REGRASP_PYTHON_PACKAGE_DIR})
  endif()
endif()
