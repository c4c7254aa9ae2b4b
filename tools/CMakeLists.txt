add_executable(regrasp regrasp/main.cc)
target_link_libraries(regrasp PRIVATE regrasp::io CLI11::CLI11)
