#include "regrasp/geometry/pose2.h"

namespace regrasp::geometry {

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace regrasp::geometry
