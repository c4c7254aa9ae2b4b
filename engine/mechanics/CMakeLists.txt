find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

regrasp_layer(mechanics
  SOURCES
    src/grasp.cc
    src/lp.cc
    src/lp_clp.cc
    src/lp_enumeration.cc
    src/wrench.cc
    src/object_motion.cc
    src/grasp_condition.cc
    src/contact_forces.cc
    src/pose_solve.cc
    src/pose_solve_ipopt.cc
    src/quasi_static.cc
    src/contact_family.cc
  PUBLIC_DEPS regrasp::contact Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::CLP PkgConfig::IPOPT)
