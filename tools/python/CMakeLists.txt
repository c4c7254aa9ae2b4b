# The Python module `regrasp` (docs/python.md): a front end like tools/regrasp, on the formats and
# planner libraries. The package is assembled in ${PROJECT_BINARY_DIR}/python/regrasp/:
# __init__.py (the Python API, copied from here) and _core (this binding), so that the tests of
# one build directory import that build's module (PYTHONPATH=${REGRASP_PYTHON_PACKAGE_DIR}).
#
# pybind11 comes from the pinned wheel in the venv (tools/requirements.txt), like LCM: the same
# version on every machine, and one that knows numpy 2 (Debian bookworm's pybind11 2.10 does not).
set(Python_EXECUTABLE ${REGRASP_PYTHON})
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND ${REGRASP_PYTHON} -c "import pybind11; print(pybind11.get_cmake_dir())"
                OUTPUT_VARIABLE REGRASP_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE pybind11_found ERROR_QUIET)
if(NOT pybind11_found EQUAL 0)
  message(FATAL_ERROR "pybind11 is not in ${REGRASP_VENV}: run `make setup` "
                      "(or configure with -DREGRASP_PYTHON_MODULE=OFF)")
endif()
find_package(pybind11 3.1 REQUIRED CONFIG PATHS ${REGRASP_PYBIND11_DIR} NO_DEFAULT_PATH)

set(REGRASP_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL
    "Where the build assembles the Python package regrasp")
# NO_EXTRAS: no LTO and no stripping, so the engine code in the module is the code the command
# line runs.
pybind11_add_module(regrasp_python MODULE NO_EXTRAS regrasp_module.cc)
set_target_properties(regrasp_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${REGRASP_PYTHON_PACKAGE_DIR}/regrasp)
target_link_libraries(regrasp_python PRIVATE regrasp::formats regrasp::planner)
# The engine's symbols stay inside the module.
target_link_options(regrasp_python PRIVATE -Wl,--exclude-libs,ALL)
configure_file(regrasp/__init__.py ${REGRASP_PYTHON_PACKAGE_DIR}/regrasp/__init__.py COPYONLY)
# The LCM message types (lcmtypes/, made by lcm-gen) belong to the package too, so that
# `from regrasp import plan_status_t` works from the venv as it does with PYTHONPATH set to
# build/lcmtypes (lcm-gen's modules import each other as `regrasp.<type>`).
set(regrasp_python_lcmtypes)
foreach(source IN LISTS REGRASP_LCMTYPES_PYTHON_SOURCES)
  get_filename_component(name ${source} NAME)
  if(name STREQUAL "__init__.py")
    continue()
  endif()
  add_custom_command(OUTPUT ${REGRASP_PYTHON_PACKAGE_DIR}/regrasp/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy ${source} ${REGRASP_PYTHON_PACKAGE_DIR}/regrasp/${name}
                     DEPENDS ${source})
  list(APPEND regrasp_python_lcmtypes ${REGRASP_PYTHON_PACKAGE_DIR}/regrasp/${name})
endforeach()
add_custom_target(regrasp_python_lcmtypes ALL DEPENDS ${regrasp_python_lcmtypes})

if(REGRASP_PYTHON_PTH)
  # The venv imports the package from this build directory (a .pth line is added to sys.path).
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/regrasp.pth "${REGRASP_PYTHON_PACKAGE_DIR}\n")
  add_custom_command(
    OUTPUT ${REGRASP_VENV_SITE}/regrasp.pth
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_BINARY_DIR}/regrasp.pth
            ${REGRASP_VENV_SITE}/regrasp.pth
    DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/regrasp.pth
    COMMENT "Pointing ${REGRASP_VENV} at ${REGRASP_PYTHON_PACKAGE_DIR} (regrasp.pth)")
  add_custom_target(regrasp_python_pth ALL DEPENDS ${REGRASP_VENV_SITE}/regrasp.pth)
endif()
