// JSON pieces shared by the writers (report.cc, plan_file.cc): the docs/formats.md §2 CONTACT
// object and the object pose. Private to the formats library.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "regrasp/contact/contact.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::formats::internal {

/// docs/formats.md §2 CONTACT, with its force (units of |g_ext|).
inline nlohmann::ordered_json ContactJson(const contact::Contact& c, double force) {
  nlohmann::ordered_json j;
  j["hand_polygon"] = c.hand_polygon;
  j["kind"] = std::string(contact::ToString(c.kind));
  j["object_feature"] = c.object_feature;
  j["hand_feature"] = c.hand_feature;
  j["point"] = {c.p_WC.x, c.p_WC.y};
  j["normal"] = {c.n_C_W.x, c.n_C_W.y};
  j["force"] = force;
  return j;
}

/// {"x", "y", "theta_rad"} of X_WO, the angle wrapped to (-pi, pi].
inline nlohmann::ordered_json PoseJson(const geometry::Pose2& X_WO) {
  return {{"x", X_WO.translation().x},
          {"y", X_WO.translation().y},
          {"theta_rad", geometry::WrapAngle(X_WO.angle_rad())}};
}

}  // namespace regrasp::formats::internal
