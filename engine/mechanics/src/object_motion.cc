#include "regrasp/mechanics/object_motion.h"

#include <algorithm>

#include "regrasp/geometry/check.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {

std::string_view ToString(MotionStatus status) {
  switch (status) {
    case MotionStatus::kStable: return "stable";
    case MotionStatus::kLosesStability: return "loses_stability";
    case MotionStatus::kInadmissible: return "inadmissible";
    case MotionStatus::kFailed: return "failed";
  }
  return "?";
}

ObjectMotion SolveObjectMotion(const Eigen::Matrix3Xd& W, const geometry::Vec2& g_ext_W,
                               const Eigen::VectorXd& normal_velocity, LpBackend backend) {
  REGRASP_DEMAND(W.cols() == normal_velocity.size());
  ObjectMotion motion;
  if (W.cols() == 0) {  // nothing touches the object: it falls
    motion.status = MotionStatus::kLosesStability;
    motion.lp.status = LpStatus::kInfeasible;
    motion.lp.backend = backend;
    return motion;
  }
  LinearProgram lp;
  lp.cost = -normal_velocity;  // maximise sum (J_n qdot)_i c_i
  lp.A_eq = W;
  lp.b_eq = -ExternalWrench(g_ext_W);
  motion.lp = SolveLp(lp, backend);
  switch (motion.lp.status) {
    case LpStatus::kOptimal: {
      motion.status = MotionStatus::kStable;
      motion.c = motion.lp.x;
      motion.maintained = motion.lp.basis;
      for (int i = 0; i < W.cols(); ++i)
        if (!std::binary_search(motion.maintained.begin(), motion.maintained.end(), i))
          motion.broken.push_back(i);
      break;
    }
    case LpStatus::kInfeasible: motion.status = MotionStatus::kLosesStability; break;
    case LpStatus::kUnbounded: motion.status = MotionStatus::kInadmissible; break;
    case LpStatus::kFailed: motion.status = MotionStatus::kFailed; break;
  }
  return motion;
}

}  // namespace regrasp::mechanics
