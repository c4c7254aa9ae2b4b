# A project of its own using an installed regrasp (tests/tools/install_test.py builds it against
# `cmake --install` output with -DCMAKE_PREFIX_PATH=<prefix> and no other hints).
cmake_minimum_required(VERSION 3.25)
project(regrasp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(regrasp REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE regrasp::formats regrasp::planner)
add_executable(every_layer every_layer.cc)
target_link_libraries(every_layer PRIVATE regrasp::app regrasp::app_reach)
