// Wrench matrix and contact normal Jacobian (thesis §2.7-2.8).
//
// For contact i with unit normal n_i (W frame, pointing into the object: the direction of the
// hand's force) at point p_i, and the object's centre of gravity at p_WOo:
//   column i of W = (n_i, r_i x n_i),  r_i = p_i - p_WOo,  r x n = r_x n_y - r_y n_x,
// so W c is the net wrench (force in W, moment about the centre of gravity) of contact force
// magnitudes c. Equilibrium under the external force g_ext (at the centre of gravity):
//   W c + (g_ext, 0) = 0,  c >= 0.
// W^T is also the Jacobian of the contacts' signed gaps with respect to the object pose
// (x, y, theta): d gap_i / d q_O = W_i^T, which the Newton pose solve uses.
//
// J_n (contacts x joints): entry (i, k) is the normal velocity n_i . v that a unit velocity of
// joint k imparts to the hand's material point at contact i; zero for palm contacts and for
// joints that do not drive the contact's link. With it the object-motion LP's cost is J_n qdot.
#pragma once

#include <Eigen/Core>
#include <span>

#include "regrasp/contact/contact.h"
#include "regrasp/geometry/hand.h"
#include "regrasp/geometry/vec2.h"

namespace regrasp::mechanics {

/// W (3 x contacts), forces in W and moments about p_WOo.
Eigen::Matrix3Xd WrenchMatrix(std::span<const contact::Contact> contacts,
                              const geometry::Vec2& p_WOo);

/// The 3-vector (g_ext_W, 0): the external wrench about the centre of gravity.
Eigen::Vector3d ExternalWrench(const geometry::Vec2& g_ext_W);

/// J_n (contacts x hand.num_joints()) at joint angles `joints_rad` (radians).
Eigen::MatrixXd NormalJacobian(const geometry::Hand& hand, std::span<const double> joints_rad,
                               std::span<const contact::Contact> contacts);

}  // namespace regrasp::mechanics
