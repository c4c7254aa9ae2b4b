cmake_minimum_required(VERSION 3.25)
project(regrasp VERSION 0.2.0 LANGUAGES CXX)

# Options live here only (engine/ and tools/ never define options).
option(REGRASP_BUILD_TESTS "Build the tests and benchmarks" ${PROJECT_IS_TOP_LEVEL})
# The Makefile (the README's `make test`, which CI runs) turns this on: a warning fails the build.
option(REGRASP_WERROR "Treat compiler warnings as errors" OFF)
# `make test-sanitize` turns this on in its own build directory: AddressSanitizer and
# UndefinedBehaviorSanitizer, any report fails the test that produced it.
option(REGRASP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Clang only: the fuzz targets (tests/fuzz) become libFuzzer binaries, and everything is built
# with ASan, UBSan and coverage instrumentation (use a build directory of its own).
option(REGRASP_LIBFUZZER "Build the fuzz targets as libFuzzer binaries (clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Results must not change with FMA contraction (determinism across machines).
add_compile_options(-ffp-contract=off -Wall -Wextra)
# GCC 12 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(REGRASP_WERROR)
  add_compile_options(-Werror)
endif()
if(REGRASP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # GCC 12's instrumented std::regex and std::function give false -Wmaybe-uninitialized reports.
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()
# The Python module `regrasp` (tools/python, docs/python.md), built into build/python/. Not in
# the sanitizer or libFuzzer builds: an ASan-instrumented module cannot be imported without
# LD_PRELOAD. REGRASP_PYTHON_PTH writes regrasp.pth into the venv's site-packages, so that the
# venv imports this build's module without PYTHONPATH; turn it off in a second build directory
# that must not take the venv over.
option(REGRASP_PYTHON_MODULE "Build the Python module regrasp (not with the sanitizers)" ON)
option(REGRASP_PYTHON_PTH "Point the venv at this build's Python module (regrasp.pth)" ON)
set(REGRASP_BUILD_PYTHON_MODULE ${REGRASP_PYTHON_MODULE})
if(REGRASP_SANITIZE OR REGRASP_LIBFUZZER)
  set(REGRASP_BUILD_PYTHON_MODULE OFF)
endif()
if(REGRASP_BUILD_PYTHON_MODULE)
  # The static libraries are linked into a shared module. Plans do not change with it
  # (-ffp-contract=off; tests/tools/plan_test.py's golden hashes).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
if(REGRASP_LIBFUZZER)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "REGRASP_LIBFUZZER=ON needs clang (-fsanitize=fuzzer), got "
                        "${CMAKE_CXX_COMPILER_ID}: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The project virtualenv (made by `make setup`) provides Python and, later, LCM.
set(REGRASP_VENV ${PROJECT_SOURCE_DIR}/.venv CACHE PATH "Project virtualenv")
set(REGRASP_PYTHON ${REGRASP_VENV}/bin/python)

# CGAL pulls in gmpxx.h, whose global lcm() collides with LCM's namespace lcm.
set(CGAL_WITH_GMPXX OFF CACHE BOOL "" FORCE)
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)

find_package(box2d REQUIRED)
find_package(CGAL REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# LCM comes from the pinned wheel in .venv (its C/C++ SDK, CMake config and lcm-gen).
execute_process(COMMAND ${REGRASP_PYTHON} -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
                OUTPUT_VARIABLE REGRASP_VENV_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(lcm 1.5.3 REQUIRED CONFIG PATHS ${REGRASP_VENV_SITE}/lib/lcm/cmake NO_DEFAULT_PATH)
include(${LCM_USE_FILE})

add_subdirectory(lcmtypes)

add_subdirectory(engine)
add_subdirectory(tools)
# install() rules and the CMake package find_package(regrasp) (docs/formats.md, installed files).
include(cmake/install.cmake)

if(REGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()

# The sanitizer build compiles its cold code at -O0: the readers and writers, the bus, the
# orchestration, the command line tools and the tests themselves (gtest, CLI11 and JSON templates,
# about nine tenths of the compile time, which -O1 with the sanitizers nearly doubles), while the
# layers the tests spend their time in (geometry, contact, mechanics, planner, reach) keep -O1.
if(REGRASP_SANITIZE)
  set(regrasp_cold_dirs engine/formats engine/bus engine/app tools)
  if(REGRASP_BUILD_TESTS)
    list(APPEND regrasp_cold_dirs tests tests/fuzz)
  endif()
  foreach(dir IN LISTS regrasp_cold_dirs)
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target IN LISTS targets)
      get_target_property(type ${target} TYPE)
      if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
        target_compile_options(${target} PRIVATE -O0)
      endif()
    endforeach()
  endforeach()
endif()
