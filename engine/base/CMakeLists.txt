# SHA-256 comes from Nettle (Debian's nettle-dev), found through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)

regrasp_layer(base
  SOURCES
    src/check.cc
    src/random.cc
    src/files.cc
    src/sha256.cc
    src/text.cc
    src/version.cc
  PRIVATE_DEPS
    PkgConfig::NETTLE)

# The git commit, read at every build (cmake/git_commit.cmake) into a generated header.
set(REGRASP_GIT_HEADER ${PROJECT_BINARY_DIR}/generated/regrasp_git_commit.h)
add_custom_target(regrasp_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${REGRASP_GIT_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${REGRASP_GIT_HEADER}
  COMMENT "Reading the git commit")
add_dependencies(regrasp_base regrasp_git_commit)
target_include_directories(regrasp_base PRIVATE ${PROJECT_BINARY_DIR}/generated)
set_source_files_properties(src/version.cc PROPERTIES
  COMPILE_DEFINITIONS REGRASP_PROJECT_VERSION="${PROJECT_VERSION}")
