// Tests for pose_solve.h: EvaluateGap, SolvePoseNewton, SolvePoseIpopt and SolvePose.
#include "regrasp/mechanics/pose_solve.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/contact/contact_finder.h"
#include "regrasp/mechanics/grasp.h"
#include "regrasp/mechanics/object_motion.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

using contact::Contact;
using contact::ContactKind;
using geometry::ConvexPolygon;
using geometry::DegToRad;
using geometry::Hand;
using geometry::kPi;
using geometry::Pose2;
using geometry::Vec2;

constexpr double kEpsilon = 0.05;  // the thesis' contact epsilon

ConvexPolygon Square(double half) {
  return ConvexPolygon({{-half, -half}, {half, -half}, {half, half}, {-half, half}});
}

// Regular polygon, vertex k at angle rotation + 2 pi k / sides (the scene file's `regular`).
ConvexPolygon Regular(int sides, double circumradius, double rotation_deg) {
  std::vector<Vec2> v;
  for (int k = 0; k < sides; ++k) {
    const double a = DegToRad(rotation_deg) + 2.0 * kPi * k / sides;
    v.push_back({circumradius * std::cos(a), circumradius * std::sin(a)});
  }
  return ConvexPolygon(v);
}

// A hand whose links are fixed world polygons: each finger has one link with joint 0 at the world
// origin, so at joint angle 0 its link frame is W. Joints must all be 0.
Hand FixedHand(std::vector<Vec2> palm_W, const std::vector<std::vector<Vec2>>& links_W) {
  geometry::HandDef def;
  def.palm.polygon = std::move(palm_W);
  for (const auto& link_W : links_W) {
    geometry::FingerDef finger;
    finger.p_PoJ_P = {0.0, 0.0};
    finger.lower_rad = -1.0;
    finger.upper_rad = 1.0;
    geometry::LinkDef link;
    link.polygon = link_W;
    finger.links = {link};
    def.fingers.push_back(finger);
  }
  return Hand(def);
}

const std::vector<Vec2> kThesisPalm = {{-50, -10}, {50, -10}, {50, 0}, {-50, 0}};

Contact Pair(int hand_polygon, ContactKind kind, int object_feature, int hand_feature) {
  Contact c;
  c.hand_polygon = hand_polygon;
  c.kind = kind;
  c.object_feature = object_feature;
  c.hand_feature = hand_feature;
  return c;
}

std::vector<contact::FeatureKey> FeatureList(const std::vector<Contact>& cs) {
  std::vector<contact::FeatureKey> out;
  for (const Contact& c : cs) out.push_back(contact::Features(c));
  std::sort(out.begin(), out.end());
  return out;
}

PoseProblem Problem(const Hand& hand, const ConvexPolygon& object, std::vector<double> joints,
                    const Pose2& guess, std::vector<Contact> maintained = {},
                    Vec2 g_ext = {0.0, -1.0}) {
  PoseProblem p;
  p.hand = &hand;
  p.object = &object;
  p.joints_rad = std::move(joints);
  p.X_WO_guess = guess;
  p.maintained = std::move(maintained);
  p.g_ext_W = g_ext;
  return p;
}

// The contact with point, normal and gap evaluated at these poses.
Contact Refreshed(Contact c, const ConvexPolygon& object, const Pose2& X_WO, const Hand& hand,
                  const std::vector<Pose2>& X_WH) {
  const ContactGap g =
      EvaluateGap(c, object, X_WO, hand.polygon(c.hand_polygon), X_WH[c.hand_polygon]);
  c.p_WC = g.p_WC;
  c.n_C_W = g.n_C_W;
  c.gap = g.gap;
  return c;
}

// |W c + g_ext| for Ipopt's active contacts and forces.
double Imbalance(const PoseResult& r, const Vec2& g_ext) {
  const Eigen::Matrix3Xd W = WrenchMatrix(r.active, r.X_WO.translation());
  const Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(
      r.forces.data(), static_cast<Eigen::Index>(r.forces.size()));
  return (W * c + ExternalWrench(g_ext)).cwiseAbs().maxCoeff();
}

double QuarterTurnError(double theta) {
  const double q = kPi / 2.0;
  return std::abs(theta - q * std::round(theta / q));
}

double PoseDifference(const Pose2& a, const Pose2& b) {
  return std::max({std::abs(a.translation().x - b.translation().x),
                   std::abs(a.translation().y - b.translation().y),
                   std::abs(a.angle_rad() - b.angle_rad())});
}

// The object-motion LP (thesis §4.4) by enumerating bases, as a reference for choosing the three
// maintained contacts: maximise Jq . c subject to W c + g = 0, c >= 0. Returns the optimal basis
// (three column indices), or nullopt when infeasible or unbounded (a ray d >= 0, W d = 0,
// Jq . d > 0 exists among the 4-column supports, which carry every extreme ray). An
// independent second answer for the contacts to maintain; the tests below check that
// SolveObjectMotion keeps the same force-carrying contacts.
std::optional<std::vector<int>> ReferenceMotionLp(const Eigen::Matrix3Xd& W, const Vec2& g,
                                                  const Eigen::VectorXd& Jq) {
  const int k = static_cast<int>(W.cols());
  for (int a = 0; a < k; ++a)
    for (int b = a + 1; b < k; ++b)
      for (int c = b + 1; c < k; ++c)
        for (int d = c + 1; d < k; ++d) {
          Eigen::Matrix<double, 3, 4> M;
          M << W.col(a), W.col(b), W.col(c), W.col(d);
          const Eigen::FullPivLU<Eigen::Matrix<double, 3, 4>> lu(M);
          if (lu.rank() != 3) continue;
          Eigen::Vector4d ray = lu.kernel().col(0);
          if (ray.minCoeff() < 0.0) ray = -ray;
          if (ray.minCoeff() < -1e-12 * ray.norm()) continue;
          const double gain = Jq[a] * ray[0] + Jq[b] * ray[1] + Jq[c] * ray[2] + Jq[d] * ray[3];
          if (gain > 1e-12 * ray.norm()) return std::nullopt;
        }
  std::optional<std::vector<int>> best;
  double best_value = -1e300;
  for (int a = 0; a < k; ++a)
    for (int b = a + 1; b < k; ++b)
      for (int c = b + 1; c < k; ++c) {
        Eigen::Matrix3d B;
        B << W.col(a), W.col(b), W.col(c);
        if (std::abs(B.determinant()) < 1e-9) continue;
        const Eigen::Vector3d f = -B.partialPivLu().solve(ExternalWrench(g));
        if (f.minCoeff() < -1e-12) continue;
        const double value = Jq[a] * f[0] + Jq[b] * f[1] + Jq[c] * f[2];
        if (value > best_value + 1e-12) {
          best_value = value;
          best = std::vector<int>{a, b, c};
        }
      }
  return best;
}

// ---------------------------------------------------------------------------------------------
// EvaluateGap

// An object vertex on the palm's top face and on a rotated finger's top face, against hand
// calculation (tolerance 1e-12).
TEST(EvaluateGapTest, VertexEdgeByHand) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const std::vector<Pose2> X_WH =
      hand.PolygonPoses(std::vector<double>{DegToRad(60.0), DegToRad(120.0)});
  const Pose2 X_WO(Vec2{1.0, 12.0}, 0.1);
  const double c = std::cos(0.1), s = std::sin(0.1);
  // Vertex 0 = (-10, -10) on the palm's top face (edge 2, y = 0, normal +y).
  const ContactGap palm =
      EvaluateGap(Pair(0, ContactKind::kVertexEdge, 0, 2), square, X_WO, hand.polygon(0), X_WH[0]);
  const Vec2 v0{1.0 - 10.0 * c + 10.0 * s, 12.0 - 10.0 * s - 10.0 * c};
  EXPECT_NEAR(palm.gap, v0.y, 1e-12);
  EXPECT_NEAR(palm.p_WC.x, v0.x, 1e-12);
  EXPECT_NEAR(palm.p_WC.y, v0.y, 1e-12);
  EXPECT_NEAR(palm.n_C_W.x, 0.0, 1e-12);
  EXPECT_NEAR(palm.n_C_W.y, 1.0, 1e-12);
  // Vertex 1 = (10, -10) against the right finger's top face (edge 2, (60, 3) -> (0, 3) in L):
  // the finger at 60 deg from (35, 0), outward normal (-sin 60, cos 60).
  const ContactGap finger =
      EvaluateGap(Pair(1, ContactKind::kVertexEdge, 1, 2), square, X_WO, hand.polygon(1), X_WH[1]);
  const Vec2 v1{1.0 + 10.0 * c + 10.0 * s, 12.0 + 10.0 * s - 10.0 * c};
  const Vec2 n{-std::sin(DegToRad(60.0)), std::cos(DegToRad(60.0))};
  const Vec2 face{35.0 - 3.0 * std::sin(DegToRad(60.0)), 3.0 * std::cos(DegToRad(60.0))};
  EXPECT_NEAR(finger.gap, geometry::Dot(n, v1 - face), 1e-12);
  EXPECT_NEAR(finger.p_WC.x, v1.x, 1e-12);
  EXPECT_NEAR(finger.p_WC.y, v1.y, 1e-12);
  EXPECT_NEAR(finger.n_C_W.x, n.x, 1e-12);
  EXPECT_NEAR(finger.n_C_W.y, n.y, 1e-12);
}

// A palm corner against the object's bottom edge (a penetration), against hand calculation:
// gap = -(R^T (h - t)).y - 10, normal -R (0, -1) (tolerance 1e-12).
TEST(EvaluateGapTest, EdgeVertexByHand) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const std::vector<Pose2> X_WH =
      hand.PolygonPoses(std::vector<double>{DegToRad(20.0), DegToRad(160.0)});
  const Pose2 X_WO(Vec2{-45.0, 11.0}, 0.2);
  const double c = std::cos(0.2), s = std::sin(0.2);
  // Palm vertex 3 = (-50, 0); square edge 0 = (-10, -10) -> (10, -10), outward normal (0, -1).
  const ContactGap g =
      EvaluateGap(Pair(0, ContactKind::kEdgeVertex, 0, 3), square, X_WO, hand.polygon(0), X_WH[0]);
  EXPECT_NEAR(g.gap, 11.0 * c - 5.0 * s - 10.0, 1e-12);
  EXPECT_LT(g.gap, 0.0);
  EXPECT_NEAR(g.p_WC.x, -50.0, 1e-12);
  EXPECT_NEAR(g.p_WC.y, 0.0, 1e-12);
  EXPECT_NEAR(g.n_C_W.x, -s, 1e-12);
  EXPECT_NEAR(g.n_C_W.y, c, 1e-12);
}

// d gap / d (x, y, theta) equals the contact's wrench column (n, r x n), by central finite
// differences (step 1e-6, tolerance 1e-6), both kinds, on seeded random poses and finger angles.
TEST(EvaluateGapTest, GradientIsWrenchColumn) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon object = Regular(7, 22.0, 0.0);
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::vector<double> joints{DegToRad(90.0 + 60.0 * u(rng)),
                                     DegToRad(90.0 + 60.0 * u(rng))};
    const std::vector<Pose2> X_WH = hand.PolygonPoses(joints);
    const Pose2 X_WO(Vec2{30.0 * u(rng), 25.0 + 10.0 * u(rng)}, 3.0 * u(rng));
    const int h = trial % hand.num_polygons();
    const ContactKind kind =
        (trial / 3) % 2 == 0 ? ContactKind::kVertexEdge : ContactKind::kEdgeVertex;
    const int object_feature = static_cast<int>(7 * (0.5 + 0.5 * u(rng))) % 7;
    const int hand_feature = static_cast<int>(4 * (0.5 + 0.5 * u(rng))) % 4;
    const Contact features = Pair(h, kind, object_feature, hand_feature);
    const Contact at = Refreshed(features, object, X_WO, hand, X_WH);
    const Eigen::Vector3d column =
        WrenchMatrix(std::vector<Contact>{at}, X_WO.translation()).col(0);
    const double step = 1e-6;
    for (int i = 0; i < 3; ++i) {
      auto gap_at = [&](double delta) {
        Vec2 t = X_WO.translation();
        double theta = X_WO.angle_rad();
        if (i == 0) t.x += delta;
        if (i == 1) t.y += delta;
        if (i == 2) theta += delta;
        return EvaluateGap(features, object, Pose2(t, theta), hand.polygon(h), X_WH[h]).gap;
      };
      const double fd = (gap_at(step) - gap_at(-step)) / (2.0 * step);
      EXPECT_NEAR(fd, column[i], 1e-6) << "trial " << trial << " component " << i;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 40);
}

// ---------------------------------------------------------------------------------------------
// SolvePoseIpopt

// A square dropped from 0.3 above the palm, tilted 0.01 rad, fingers open: Ipopt lands it flat
// (y = 10 and theta a quarter-turn multiple to 1e-8) on its two bottom vertices with 0.5 each
// (1e-7) balancing gravity (1e-9). x is not asserted beyond staying on the palm: frictionless,
// nothing acts along x, so every x is an equilibrium.
TEST(SolvePoseIpoptTest, SquareSettlesFlatOnPalm) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const std::vector<double> joints{DegToRad(20.0), DegToRad(160.0)};
  const PoseResult r = SolvePoseIpopt(Problem(hand, square, joints, Pose2(Vec2{0.0, 10.3}, 0.01)));
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_EQ(r.solver, PoseSolver::kIpopt);
  EXPECT_TRUE(r.message.empty());
  EXPECT_GT(r.iterations, 0);
  EXPECT_NEAR(r.X_WO.translation().y, 10.0, 1e-8);
  EXPECT_LE(QuarterTurnError(r.X_WO.angle_rad()), 1e-8);
  EXPECT_LT(std::abs(r.X_WO.translation().x), 40.0);
  EXPECT_LE(r.residual, 1e-10);
  // The fingers stay clear of the object.
  const std::vector<Pose2> X_WH = hand.PolygonPoses(joints);
  for (int h : {1, 2})
    EXPECT_GT(
        geometry::PolygonDistance(square.Transformed(r.X_WO), hand.polygon(h).Transformed(X_WH[h])),
        5.0);
  // Exactly the two bottom vertices on the palm's top face, sorted, with refreshed geometry.
  ASSERT_EQ(r.active.size(), 2u);
  ASSERT_EQ(r.forces.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(Features(r.active[i]), Features(Pair(0, ContactKind::kVertexEdge, i, 2)));
    EXPECT_NEAR(r.forces[i], 0.5, 1e-7);
    EXPECT_NEAR(r.active[i].gap, 0.0, 1e-9);
    EXPECT_NEAR(r.active[i].p_WC.y, 0.0, 1e-9);
    EXPECT_NEAR(r.active[i].n_C_W.y, 1.0, 1e-12);
  }
  EXPECT_LE(Imbalance(r, {0.0, -1.0}), 1e-9);
}

// Ipopt writes nothing to stdout: no banner (checked in a fresh process, since Ipopt prints its
// banner once per process) and no iteration log.
TEST(SolvePoseIpoptTest, PrintsNothingToStdout) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const PoseProblem p =
      Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)}, Pose2(Vec2{0.0, 10.3}, 0.01));
  const std::string style = GTEST_FLAG_GET(death_test_style);
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // re-executes the binary: a fresh process
  EXPECT_EXIT(
      {
        testing::internal::CaptureStdout();
        const PoseResult r = SolvePoseIpopt(p);
        const std::string out = testing::internal::GetCapturedStdout();
        std::fprintf(stderr, "status %d, stdout [%s]", static_cast<int>(r.status), out.c_str());
        std::exit(out.empty() && r.status == PoseStatus::kSolved ? 0 : 1);
      },
      testing::ExitedWithCode(0), "");
  GTEST_FLAG_SET(death_test_style, style);
  testing::internal::CaptureStdout();
  const PoseResult r = SolvePoseIpopt(p);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(r.status, PoseStatus::kSolved);
}

// A thin horizontal bar (half-width 3) carries a square; with search radius 10 the square's
// bottom vertices are also within reach of the bar's underside, whose line they are behind. Those
// pairs must not enter (they would demand the vertices pass through the bar): the square settles
// on the bar's top face at y = 13 (1e-8).
TEST(SolvePoseIpoptTest, IgnoresEdgeLinesBehindAThinBar) {
  const Hand hand = FixedHand({{-50, -80}, {50, -80}, {50, -70}, {-50, -70}},
                              {{{-40, -3}, {40, -3}, {40, 3}, {-40, 3}}});
  const ConvexPolygon square = Square(10.0);
  PoseProblem p = Problem(hand, square, {0.0}, Pose2(Vec2{0.0, 13.4}, -0.02));
  p.search_radius = 10.0;
  const PoseResult r = SolvePoseIpopt(p);
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_NEAR(r.X_WO.translation().y, 13.0, 1e-8);
  EXPECT_LE(QuarterTurnError(r.X_WO.angle_rad()), 1e-8);
  ASSERT_EQ(r.active.size(), 2u);
  for (const Contact& c : r.active) EXPECT_EQ(c.hand_polygon, 1);
  EXPECT_LE(Imbalance(r, p.g_ext_W), 1e-9);
}

// A square against a hand corner under a slanted load: a hand vertex on an object edge
// (edge_vertex) takes the sideways load 0.3 and the palm the rest (1e-7), balanced to 1e-9.
TEST(SolvePoseIpoptTest, HandVertexOnObjectEdgeCarriesSidewaysLoad) {
  const Hand hand = FixedHand(kThesisPalm, {{{12, 10}, {20, 5}, {20, 15}}});
  const ConvexPolygon square = Square(10.0);
  PoseProblem p = Problem(hand, square, {0.0}, Pose2(Vec2{0.3, 10.5}, 0.05), {}, {0.3, -1.0});
  p.search_radius = 3.0;
  const PoseResult r = SolvePoseIpopt(p);
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_NEAR(r.X_WO.translation().x, 2.0, 1e-8);
  EXPECT_NEAR(r.X_WO.translation().y, 10.0, 1e-8);
  EXPECT_NEAR(r.X_WO.angle_rad(), 0.0, 1e-8);
  ASSERT_EQ(r.active.size(), 3u);
  EXPECT_EQ(Features(r.active[2]), Features(Pair(1, ContactKind::kEdgeVertex, 1, 0)));
  EXPECT_NEAR(r.forces[2], 0.3, 1e-7);
  EXPECT_NEAR(r.active[2].n_C_W.x, -1.0, 1e-8);
  EXPECT_NEAR(r.forces[0] + r.forces[1], 1.0, 1e-7);
  EXPECT_LE(Imbalance(r, p.g_ext_W), 1e-9);
}

// Fingers far away, the square floating 0.5 above the palm and gravity sideways (1, 0): nothing
// holds it, so it runs to the search box: kLostContact with a message.
TEST(SolvePoseIpoptTest, SidewaysGravityLosesContact) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseIpopt(Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)},
                                              Pose2(Vec2{0.0, 10.5}, 0.0), {}, {1.0, 0.0}));
  EXPECT_EQ(r.status, PoseStatus::kLostContact);
  EXPECT_EQ(r.solver, PoseSolver::kIpopt);
  EXPECT_NE(r.message.find("not held"), std::string::npos) << r.message;
  EXPECT_GT(r.X_WO.translation().x, 10.0);
  EXPECT_TRUE(r.active.empty());
}

// Far from everything (no feature pair in reach) under gravity: falls to the box, kLostContact.
TEST(SolvePoseIpoptTest, NoPairsInReachLosesContact) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseIpopt(
      Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)}, Pose2(Vec2{0.0, 300.0}, 0.0)));
  EXPECT_EQ(r.status, PoseStatus::kLostContact);
  EXPECT_NE(r.message.find("not held"), std::string::npos) << r.message;
}

// A square of side 20 between the palm (y = 0) and a bar whose underside is at y = 15: no pose
// near the guess avoids penetration, so kFailed with an "infeasible: ..." message.
TEST(SolvePoseIpoptTest, SqueezedSquareIsInfeasible) {
  const Hand hand = FixedHand(kThesisPalm, {{{-30, 15}, {30, 15}, {30, 38}, {-30, 38}}});
  const ConvexPolygon square = Square(10.0);
  PoseProblem p = Problem(hand, square, {0.0}, Pose2(Vec2{0.0, 10.0}, 0.0));
  p.search_radius = 6.0;
  const PoseResult r = SolvePoseIpopt(p);
  EXPECT_EQ(r.status, PoseStatus::kFailed);
  EXPECT_EQ(r.message.rfind("infeasible: ", 0), 0u) << r.message;
  EXPECT_GT(r.residual, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// SolvePoseNewton

// Nothing to keep: kFailed with a message.
TEST(SolvePoseNewtonTest, NoMaintainedContactsFail) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseNewton(
      Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)}, Pose2(Vec2{0.0, 10.2}, 0.01)));
  EXPECT_EQ(r.status, PoseStatus::kFailed);
  EXPECT_EQ(r.solver, PoseSolver::kNewton);
  EXPECT_NE(r.message.find("no maintained contacts"), std::string::npos) << r.message;
}

// Two palm contacts: the minimum-norm steps close both gaps (residual 1e-10) and leave the
// unconstrained slide alone: x stays at the guess to 1e-12.
TEST(SolvePoseNewtonTest, TwoContactsLeaveTheSlideAlone) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseNewton(
      Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)}, Pose2(Vec2{3.0, 10.2}, 0.01),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2)}));
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_LE(r.residual, 1e-10);
  EXPECT_NEAR(r.X_WO.translation().x, 3.0, 1e-12);
  EXPECT_NEAR(r.X_WO.translation().y, 10.0, 1e-9);
  EXPECT_NEAR(r.X_WO.angle_rad(), 0.0, 1e-10);
}

// A square clamped between the palm and a bar exactly 20 above it: three parallel normals, yet
// consistent gaps, so Newton closes them (1e-10) without moving along the free x.
TEST(SolvePoseNewtonTest, ParallelNormalsWithConsistentGapsSolve) {
  const Hand hand = FixedHand(kThesisPalm, {{{-30, 20}, {30, 20}, {30, 26}, {-30, 26}}});
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseNewton(
      Problem(hand, square, {0.0}, Pose2(Vec2{1.0, 10.1}, 0.0),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kVertexEdge, 2, 0)}));
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_LE(r.residual, 1e-10);
  EXPECT_NEAR(r.X_WO.translation().x, 1.0, 1e-12);
  EXPECT_NEAR(r.X_WO.translation().y, 10.0, 1e-9);
}

// The same clamp 20.5 high cannot keep all three contacts, and the three parallel normals leave
// W singular: kIllConditioned naming the singular-value ratio.
TEST(SolvePoseNewtonTest, InconsistentParallelContactsAreIllConditioned) {
  const Hand hand = FixedHand(kThesisPalm, {{{-30, 20.5}, {30, 20.5}, {30, 26}, {-30, 26}}});
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseNewton(
      Problem(hand, square, {0.0}, Pose2(Vec2{0.0, 10.1}, 0.0),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kVertexEdge, 2, 0)}));
  EXPECT_EQ(r.status, PoseStatus::kIllConditioned);
  EXPECT_NE(r.message.find("near-singular"), std::string::npos) << r.message;
  EXPECT_GT(r.residual, 0.1);
}

// A square of side 20 between two walls 19.5 apart, resting on the palm: the four contacts are
// independent (rank 3) but cannot all be kept: kNoConvergence with the reason.
TEST(SolvePoseNewtonTest, InconsistentIndependentContactsGiveNoConvergence) {
  const Hand hand = FixedHand(kThesisPalm, {{{-19.75, 0}, {-9.75, 0}, {-9.75, 30}, {-19.75, 30}},
                                            {{9.75, 0}, {19.75, 0}, {19.75, 30}, {9.75, 30}}});
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePoseNewton(
      Problem(hand, square, {0.0, 0.0}, Pose2(Vec2{0.0, 10.0}, 0.0),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kVertexEdge, 0, 1), Pair(2, ContactKind::kVertexEdge, 1, 3)}));
  EXPECT_EQ(r.status, PoseStatus::kNoConvergence) << r.message;
  EXPECT_NE(r.message.find("cannot all be kept"), std::string::npos) << r.message;
  EXPECT_GT(r.residual, 0.1);
}

// Hand vertices 0.1 inside the midpoints of an equilateral triangle's edges: the three normals
// pass through one point (the centroid), so W is singular to round-off, and the squeeze cannot
// be relieved: kIllConditioned naming the singular-value ratio.
TEST(SolvePoseNewtonTest, ConcurrentNormalsAreIllConditioned) {
  const ConvexPolygon triangle = Regular(3, 20.0, 90.0);
  std::vector<std::vector<Vec2>> tips;
  std::vector<Contact> maintained;
  for (int e = 0; e < 3; ++e) {
    const Vec2 out = triangle.OutwardNormal(e);
    const Vec2 tip = (triangle.vertex(e) + triangle.vertex(e + 1)) / 2.0 - 0.1 * out;
    const Vec2 side = geometry::Perp(out);
    // A small triangle whose vertex 0 pokes 0.1 into the object at the edge's midpoint.
    tips.push_back({tip, tip + 5.0 * out - 3.0 * side, tip + 5.0 * out + 3.0 * side});
    maintained.push_back(Pair(e, ContactKind::kEdgeVertex, e, 0));
  }
  const Hand hand = FixedHand(tips[0], {tips[1], tips[2]});
  const PoseResult r =
      SolvePoseNewton(Problem(hand, triangle, {0.0, 0.0}, Pose2(Vec2{0.05, 0.1}, 0.0), maintained));
  EXPECT_EQ(r.status, PoseStatus::kIllConditioned) << r.message;
  EXPECT_NE(r.message.find("near-singular"), std::string::npos) << r.message;
}

// Zero iterations allowed from a guess with non-zero gaps: kNoConvergence; with the default
// limit the same problem converges to the corner (x = 2, y = 10, theta = 0) to 1e-9.
TEST(SolvePoseNewtonTest, IterationLimit) {
  const Hand hand = FixedHand(kThesisPalm, {{{12, 10}, {20, 5}, {20, 15}}});
  const ConvexPolygon square = Square(10.0);
  PoseProblem p =
      Problem(hand, square, {0.0}, Pose2(Vec2{1.8, 10.2}, 0.01),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kEdgeVertex, 1, 0)});
  p.max_iterations = 0;
  const PoseResult r = SolvePoseNewton(p);
  EXPECT_EQ(r.status, PoseStatus::kNoConvergence);
  EXPECT_NE(r.message.find("after 0 iterations"), std::string::npos) << r.message;
  p.max_iterations = 50;
  const PoseResult ok = SolvePoseNewton(p);
  ASSERT_EQ(ok.status, PoseStatus::kSolved) << ok.message;
  EXPECT_LE(ok.residual, 1e-10);
  EXPECT_NEAR(ok.X_WO.translation().x, 2.0, 1e-9);
  EXPECT_NEAR(ok.X_WO.translation().y, 10.0, 1e-9);
  EXPECT_NEAR(ok.X_WO.angle_rad(), 0.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Grasps placed by PlaceGrasp (thesis hand), solved by both backends.

struct PlacedGrasp {
  Hand hand;
  ConvexPolygon object;
  HandObjectState state;
  std::vector<Contact> contacts;  // ContactFinder, epsilon 0.05
};

PlacedGrasp Place(ConvexPolygon object, int palm_edge) {
  Hand hand(geometry::ThesisHand());
  const PlacementResult placed = PlaceGrasp(hand, object, GraspDef{palm_edge, 0.0}, kEpsilon);
  REGRASP_DEMAND_MSG(placed.ok(), placed.message);
  const contact::ContactFinder finder(object, hand.polygons(), {kEpsilon});
  std::vector<Contact> contacts =
      finder.Find(placed.state.X_WO, hand.PolygonPoses(placed.state.joints_rad));
  return PlacedGrasp{std::move(hand), std::move(object), placed.state, std::move(contacts)};
}

// The thesis' seven-sided object (circumradius 22, vertex k at 2 pi k / 7) on palm edge 1.
const PlacedGrasp& Heptagon() {
  static const PlacedGrasp grasp = Place(Regular(7, 22.0, 0.0), 1);
  return grasp;
}

// Gravity of the hand turned by 15 deg: it pulls the object toward the right finger.
const Vec2 kTilted{std::sin(DegToRad(15.0)), -std::cos(DegToRad(15.0))};

// The reference LP's maintained contacts for joint increment dq at state (joints, X_WO), or
// nullopt (infeasible / unbounded).
std::optional<std::vector<Contact>> MaintainedByLp(const Hand& hand,
                                                   const std::vector<Contact>& contacts,
                                                   const std::vector<double>& joints,
                                                   const Pose2& X_WO, const Vec2& g,
                                                   const std::vector<double>& dq) {
  const Eigen::Matrix3Xd W = WrenchMatrix(contacts, X_WO.translation());
  const Eigen::VectorXd Jq =
      NormalJacobian(hand, joints, contacts) *
      Eigen::Map<const Eigen::VectorXd>(dq.data(), static_cast<Eigen::Index>(dq.size()));
  const std::optional<std::vector<int>> basis = ReferenceMotionLp(W, g, Jq);
  if (!basis) return std::nullopt;
  std::vector<Contact> kept;
  for (int i : *basis) kept.push_back(contacts[i]);
  return kept;
}

// Forces -W^-1 g of three contacts refreshed at a pose (nullopt when W is singular).
std::optional<Eigen::Vector3d> ThreeContactForces(const std::vector<Contact>& features,
                                                  const PoseProblem& p, const Pose2& X_WO) {
  const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
  std::vector<Contact> at;
  for (const Contact& c : features) at.push_back(Refreshed(c, *p.object, X_WO, *p.hand, X_WH));
  const Eigen::Matrix3d W = WrenchMatrix(at, X_WO.translation());
  if (std::abs(W.determinant()) < 1e-9) return std::nullopt;
  return Eigen::Vector3d(-W.partialPivLu().solve(ExternalWrench(p.g_ext_W)));
}

// Solves one three-contact increment with both backends and checks they agree: Newton residual
// 1e-9, poses to 1e-8, Ipopt's active set = the maintained contacts, its forces = Newton's
// -W^-1 g (1e-7) and balanced (1e-9), no penetration beyond 1e-9.
void ExpectBackendsAgree(const PoseProblem& p) {
  const PoseResult newton = SolvePoseNewton(p);
  const PoseResult ipopt = SolvePoseIpopt(p);
  ASSERT_EQ(newton.status, PoseStatus::kSolved) << newton.message;
  ASSERT_EQ(ipopt.status, PoseStatus::kSolved) << ipopt.message;
  EXPECT_EQ(newton.solver, PoseSolver::kNewton);
  EXPECT_EQ(ipopt.solver, PoseSolver::kIpopt);
  EXPECT_LT(newton.residual, 1e-9);
  EXPECT_LE(PoseDifference(newton.X_WO, ipopt.X_WO), 1e-8);
  EXPECT_EQ(FeatureList(ipopt.active), FeatureList(p.maintained));
  EXPECT_LE(Imbalance(ipopt, p.g_ext_W), 1e-9);
  const std::optional<Eigen::Vector3d> c = ThreeContactForces(ipopt.active, p, newton.X_WO);
  ASSERT_TRUE(c.has_value());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ipopt.forces[i], (*c)[i], 1e-7);
  const std::vector<Pose2> X_WH = p.hand->PolygonPoses(p.joints_rad);
  EXPECT_LE(contact::MaxPenetration(*p.object, ipopt.X_WO, p.hand->polygons(), X_WH), 1e-9);
  EXPECT_LE(contact::MaxPenetration(*p.object, newton.X_WO, p.hand->polygons(), X_WH), 1e-9);
}

// The placed heptagon touches palm (vertices 1, 2), right finger (vertex 4) and left finger
// (vertex 6); Newton keeps all four consistent contacts from a perturbed guess (1e-9). Their
// gaps agree only to ~1e-11 (PlaceGrasp's bisection), so residual_tol is 1e-10 here.
TEST(PoseSolveGraspTest, NewtonKeepsFourConsistentContacts) {
  const PlacedGrasp& g = Heptagon();
  ASSERT_EQ(FeatureList(g.contacts), FeatureList({Pair(0, ContactKind::kVertexEdge, 1, 2),
                                                  Pair(0, ContactKind::kVertexEdge, 2, 2),
                                                  Pair(1, ContactKind::kVertexEdge, 4, 2),
                                                  Pair(2, ContactKind::kVertexEdge, 6, 0)}));
  const Pose2 guess(g.state.X_WO.translation() + Vec2{0.01, -0.02},
                    g.state.X_WO.angle_rad() + 0.003);
  PoseProblem p = Problem(g.hand, g.object, g.state.joints_rad, guess, g.contacts);
  p.residual_tol = 1e-10;  // PlaceGrasp leaves the finger gaps at ~1e-11
  const PoseResult r = SolvePoseNewton(p);
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_LE(PoseDifference(r.X_WO, g.state.X_WO), 1e-9);
}

// Hand turned 15 deg, the right finger retreats 0.2 deg: the object slides after it on the palm.
// The reference LP keeps palm vertices 1, 2 and the right finger, and so does SolveObjectMotion
// (the finger carries force, so it is maintained though it retreats); Newton and Ipopt agree.
TEST(PoseSolveGraspTest, HeptagonFollowsARetreatingFinger) {
  const PlacedGrasp& g = Heptagon();
  const std::vector<double> dq{-DegToRad(0.2), 0.0};
  const auto maintained =
      MaintainedByLp(g.hand, g.contacts, g.state.joints_rad, g.state.X_WO, kTilted, dq);
  ASSERT_TRUE(maintained.has_value());
  EXPECT_EQ(FeatureList(*maintained), FeatureList({Pair(0, ContactKind::kVertexEdge, 1, 2),
                                                   Pair(0, ContactKind::kVertexEdge, 2, 2),
                                                   Pair(1, ContactKind::kVertexEdge, 4, 2)}));
  const ObjectMotion lp = SolveObjectMotion(
      WrenchMatrix(g.contacts, g.state.X_WO.translation()), kTilted,
      NormalJacobian(g.hand, g.state.joints_rad, g.contacts) * Eigen::Vector2d(dq[0], dq[1]),
      LpBackend::kClp, 22.0);
  ASSERT_EQ(lp.status, MotionStatus::kStable);
  std::vector<Contact> by_motion;
  for (int i : lp.maintained) by_motion.push_back(g.contacts[i]);
  EXPECT_EQ(FeatureList(by_motion), FeatureList(*maintained));
  const std::vector<double> joints{g.state.joints_rad[0] + dq[0], g.state.joints_rad[1]};
  ExpectBackendsAgree(Problem(g.hand, g.object, joints, g.state.X_WO, *maintained, kTilted));
}

// Hand turned 15 deg, left finger opened 3 deg (three contacts left), then the right finger
// pushes 0.2 deg toward the object: it slides up the tilted palm. The reference LP and
// SolveObjectMotion both keep all three contacts; Newton and Ipopt agree.
TEST(PoseSolveGraspTest, HeptagonPushedByOneFinger) {
  const PlacedGrasp& g = Heptagon();
  const std::vector<double> opened{g.state.joints_rad[0], g.state.joints_rad[1] + DegToRad(3.0)};
  const contact::ContactFinder finder(g.object, g.hand.polygons(), {kEpsilon});
  const std::vector<Contact> contacts = finder.Find(g.state.X_WO, g.hand.PolygonPoses(opened));
  ASSERT_EQ(contacts.size(), 3u);
  const std::vector<double> dq{DegToRad(0.2), 0.0};
  const auto maintained = MaintainedByLp(g.hand, contacts, opened, g.state.X_WO, kTilted, dq);
  ASSERT_TRUE(maintained.has_value());
  EXPECT_EQ(FeatureList(*maintained), FeatureList(contacts));
  // The object-motion LP agrees: stable, all three maintained.
  const ObjectMotion lp =
      SolveObjectMotion(WrenchMatrix(contacts, g.state.X_WO.translation()), kTilted,
                        NormalJacobian(g.hand, opened, contacts) * Eigen::Vector2d(dq[0], dq[1]),
                        LpBackend::kClp, g.object.BoundingRadius());
  EXPECT_EQ(lp.status, MotionStatus::kStable);
  EXPECT_EQ(lp.maintained, (std::vector<int>{0, 1, 2}));
  const std::vector<double> joints{opened[0] + dq[0], opened[1]};
  ExpectBackendsAgree(Problem(g.hand, g.object, joints, g.state.X_WO, *maintained, kTilted));
}

// In the four-contact grasp the right finger pushing 0.2 deg in squeezes a form closure: the LP
// is unbounded (inadmissible, for the reference and SolveObjectMotion alike); Newton, told to
// keep three contacts, "solves" into the left finger (penetration > 1e-3), while Ipopt reports
// the squeeze as infeasible.
TEST(PoseSolveGraspTest, SqueezingAFormClosureIsInfeasibleForIpopt) {
  const PlacedGrasp& g = Heptagon();
  const std::vector<double> dq{DegToRad(0.2), 0.0};
  EXPECT_FALSE(MaintainedByLp(g.hand, g.contacts, g.state.joints_rad, g.state.X_WO, kTilted, dq)
                   .has_value());
  const ObjectMotion lp = SolveObjectMotion(
      WrenchMatrix(g.contacts, g.state.X_WO.translation()), kTilted,
      NormalJacobian(g.hand, g.state.joints_rad, g.contacts) * Eigen::Vector2d(dq[0], dq[1]),
      LpBackend::kClp, g.object.BoundingRadius());
  EXPECT_EQ(lp.status, MotionStatus::kInadmissible);
  const std::vector<double> joints{g.state.joints_rad[0] + dq[0], g.state.joints_rad[1]};
  const PoseProblem p = Problem(g.hand, g.object, joints, g.state.X_WO,
                                {g.contacts[0], g.contacts[1], g.contacts[2]}, kTilted);
  const PoseResult newton = SolvePoseNewton(p);
  ASSERT_EQ(newton.status, PoseStatus::kSolved) << newton.message;
  const std::vector<Pose2> X_WH = g.hand.PolygonPoses(joints);
  EXPECT_GT(contact::MaxPenetration(g.object, newton.X_WO, g.hand.polygons(), X_WH), 1e-3);
  const PoseResult ipopt = SolvePoseIpopt(p);
  EXPECT_EQ(ipopt.status, PoseStatus::kFailed);
  EXPECT_EQ(ipopt.message.rfind("infeasible: ", 0), 0u) << ipopt.message;
}

// Seeded property test over 240 random increments (each joint within +-0.3 deg, hand turned
// within +-25 deg) from the six shipped scenes' start grasps:
//  - wherever Ipopt solves, nothing penetrates by more than 1e-9, forces are positive and
//    balance g_ext to 1e-9;
//  - where the reference LP calls the increment inadmissible, Ipopt does not solve: it reports
//    the squeeze infeasible or, where the line constraints let the object escape far, lost;
//  - wherever Newton (on the LP's three contacts) solves to a pose that penetrates nothing and
//    whose three forces are strictly positive, Ipopt agrees to 1e-8 with the same active set.
TEST(PoseSolveGraspTest, RandomIncrementsBackendsAgree) {
  const std::vector<PlacedGrasp> grasps = {
      Place(Regular(7, 22.0, 0.0), 1),
      Place(Regular(5, 22.0, 18.0), 1),
      Place(Regular(4, 21.0, 45.0), 0),
      Place(Regular(3, 24.0, 90.0), 0),
      Place(ConvexPolygon({{-18, -12}, {6, -16}, {20, -4}, {16, 12}, {-2, 18}, {-20, 4}}), 0),
      Place(Regular(12, 22.0, 0.0), 0)};
  std::mt19937_64 rng(0x5eed2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int ipopt_solved = 0, inadmissible = 0, escaped = 0, compared = 0;
  for (int trial = 0; trial < 240; ++trial) {
    const PlacedGrasp& g = grasps[trial % grasps.size()];
    const double tilt = DegToRad(25.0) * u(rng);
    const Vec2 gravity{std::sin(tilt), -std::cos(tilt)};
    const std::vector<double> dq{DegToRad(0.3) * u(rng), DegToRad(0.3) * u(rng)};
    const std::vector<double> joints{g.state.joints_rad[0] + dq[0], g.state.joints_rad[1] + dq[1]};
    const std::vector<Pose2> X_WH = g.hand.PolygonPoses(joints);
    const auto maintained =
        MaintainedByLp(g.hand, g.contacts, g.state.joints_rad, g.state.X_WO, gravity, dq);
    const PoseProblem p = Problem(g.hand, g.object, joints, g.state.X_WO,
                                  maintained.value_or(std::vector<Contact>{}), gravity);
    const PoseResult ipopt = SolvePoseIpopt(p);
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + ipopt.message);
    if (ipopt.status == PoseStatus::kSolved) {
      ++ipopt_solved;
      EXPECT_LE(contact::MaxPenetration(g.object, ipopt.X_WO, g.hand.polygons(), X_WH), 1e-9);
      EXPECT_LE(ipopt.residual, 1e-9);
      for (double f : ipopt.forces) EXPECT_GT(f, 0.0);
      EXPECT_LE(Imbalance(ipopt, gravity), 1e-9);
    }
    const Eigen::VectorXd Jq =
        NormalJacobian(g.hand, g.state.joints_rad, g.contacts) * Eigen::Vector2d(dq[0], dq[1]);
    if (!maintained &&
        !ReferenceMotionLp(WrenchMatrix(g.contacts, g.state.X_WO.translation()), gravity, Jq)) {
      // Infeasible or unbounded; the start grasps always balance g_ext, so unbounded.
      ++inadmissible;
      if (ipopt.status == PoseStatus::kFailed) {
        EXPECT_EQ(ipopt.message.rfind("infeasible: ", 0), 0u);
      } else
        EXPECT_EQ(ipopt.status, PoseStatus::kLostContact);
      escaped += ipopt.status == PoseStatus::kLostContact;
      continue;
    }
    const PoseResult newton = SolvePoseNewton(p);
    if (newton.status != PoseStatus::kSolved) continue;
    if (contact::MaxPenetration(g.object, newton.X_WO, g.hand.polygons(), X_WH) > 1e-9) continue;
    const std::optional<Eigen::Vector3d> c = ThreeContactForces(p.maintained, p, newton.X_WO);
    if (!c || !(c->minCoeff() > 1e-6)) continue;
    ++compared;
    ASSERT_EQ(ipopt.status, PoseStatus::kSolved);
    EXPECT_LE(PoseDifference(newton.X_WO, ipopt.X_WO), 1e-8);
    EXPECT_EQ(FeatureList(ipopt.active), FeatureList(p.maintained));
    // The engine's object-motion LP maintains the same contacts: every one that carries force,
    // plus only contacts the object stays on with zero force (tight, c = 0).
    const ObjectMotion om =
        SolveObjectMotion(WrenchMatrix(g.contacts, g.state.X_WO.translation()), gravity, Jq,
                          LpBackend::kClp, g.object.BoundingRadius());
    ASSERT_EQ(om.status, MotionStatus::kStable);
    std::vector<Contact> kept;
    for (int i : om.maintained) {
      if (om.c(i) > 1e-9) kept.push_back(g.contacts[i]);
    }
    EXPECT_EQ(FeatureList(kept), FeatureList(p.maintained));
  }
  // Enough of each kind of case to mean something (the split is fixed by the seed).
  EXPECT_GE(ipopt_solved, 80);
  EXPECT_GE(inadmissible, 40);
  EXPECT_GE(compared, 80);
  std::printf(
      "[ stats    ] of 240: ipopt solved %d; inadmissible %d (%d reported lost); compared with "
      "newton %d\n",
      ipopt_solved, inadmissible, escaped, compared);
}

// ---------------------------------------------------------------------------------------------
// SolvePose (dispatcher)

// Three well-conditioned maintained contacts: Newton answers.
TEST(SolvePoseTest, UsesNewtonWhenItSolves) {
  const Hand hand = FixedHand(kThesisPalm, {{{12, 10}, {20, 5}, {20, 15}}});
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePose(
      Problem(hand, square, {0.0}, Pose2(Vec2{1.8, 10.2}, 0.01),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kEdgeVertex, 1, 0)}));
  EXPECT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_EQ(r.solver, PoseSolver::kNewton);
  EXPECT_TRUE(r.message.empty());
}

// Newton cannot keep the 20.5-high clamp's three contacts; SolvePose falls back to Ipopt, which
// settles the square on the palm (the bar carries nothing): solver kIpopt, kSolved, y = 10 (1e-8).
TEST(SolvePoseTest, FallsBackToIpoptWhenNewtonFails) {
  const Hand hand = FixedHand(kThesisPalm, {{{-30, 20.5}, {30, 20.5}, {30, 26}, {-30, 26}}});
  const ConvexPolygon square = Square(10.0);
  const PoseProblem p =
      Problem(hand, square, {0.0}, Pose2(Vec2{0.0, 10.1}, 0.0),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kVertexEdge, 2, 0)});
  ASSERT_NE(SolvePoseNewton(p).status, PoseStatus::kSolved);
  const PoseResult r = SolvePose(p);
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_EQ(r.solver, PoseSolver::kIpopt);
  EXPECT_TRUE(r.message.empty());
  EXPECT_NEAR(r.X_WO.translation().y, 10.0, 1e-8);
  ASSERT_EQ(r.active.size(), 2u);
  EXPECT_EQ(r.active[0].hand_polygon, 0);
  EXPECT_EQ(r.active[1].hand_polygon, 0);
}

// When both fail, the message gives Newton's reason and then Ipopt's.
TEST(SolvePoseTest, FallbackFailureReportsBothReasons) {
  const Hand hand = FixedHand(kThesisPalm, {{{-30, 15}, {30, 15}, {30, 38}, {-30, 38}}});
  const ConvexPolygon square = Square(10.0);
  PoseProblem p =
      Problem(hand, square, {0.0}, Pose2(Vec2{0.0, 10.0}, 0.0),
              {Pair(0, ContactKind::kVertexEdge, 0, 2), Pair(0, ContactKind::kVertexEdge, 1, 2),
               Pair(1, ContactKind::kVertexEdge, 2, 0)});
  p.search_radius = 6.0;
  const PoseResult r = SolvePose(p);
  EXPECT_EQ(r.status, PoseStatus::kFailed);
  EXPECT_EQ(r.solver, PoseSolver::kIpopt);
  EXPECT_EQ(r.message.rfind("newton: ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("; ipopt: infeasible: "), std::string::npos) << r.message;
}

// Without maintained contacts Newton has nothing to do and Ipopt answers; a lost object's
// message carries both reasons.
TEST(SolvePoseTest, NoMaintainedContactsGoToIpopt) {
  const Hand hand(geometry::ThesisHand());
  const ConvexPolygon square = Square(10.0);
  const PoseResult r = SolvePose(
      Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)}, Pose2(Vec2{0.0, 10.3}, 0.01)));
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_EQ(r.solver, PoseSolver::kIpopt);
  const PoseResult lost = SolvePose(Problem(hand, square, {DegToRad(20.0), DegToRad(160.0)},
                                            Pose2(Vec2{0.0, 10.5}, 0.0), {}, {1.0, 0.0}));
  EXPECT_EQ(lost.status, PoseStatus::kLostContact);
  EXPECT_EQ(lost.message.rfind("newton: no maintained contacts", 0), 0u) << lost.message;
  EXPECT_NE(lost.message.find("; ipopt: object not held"), std::string::npos) << lost.message;
}

// ToString names every solver and status.
TEST(PoseSolveTest, ToStringNames) {
  EXPECT_EQ(ToString(PoseSolver::kNewton), "newton");
  EXPECT_EQ(ToString(PoseSolver::kIpopt), "ipopt");
  EXPECT_EQ(ToString(PoseStatus::kSolved), "solved");
  EXPECT_EQ(ToString(PoseStatus::kIllConditioned), "ill_conditioned");
  EXPECT_EQ(ToString(PoseStatus::kNoConvergence), "no_convergence");
  EXPECT_EQ(ToString(PoseStatus::kLostContact), "lost_contact");
  EXPECT_EQ(ToString(PoseStatus::kFailed), "failed");
}

// Four maintained contacts that cannot all be kept: the square flat on the palm (two palm
// contacts) with both fingers touching, and the left finger then opened by 1 deg. Newton on all
// four cannot close the left gap without breaking the right contact; SolvePose drops one
// contact: the pose nearest the guess (the object where it was) with the dropped contact apart
// is the object left in place (1e-9), as nothing pushes it.
TEST(SolvePoseTest, UnkeepableFourContactsDropTheSeparatingOne) {
  const PlacedGrasp g = Place(Square(10.0), 0);
  ASSERT_EQ(g.contacts.size(), 4u);
  PoseProblem p;
  p.hand = &g.hand;
  p.object = &g.object;
  p.joints_rad = g.state.joints_rad;
  p.joints_rad[1] +=
      DegToRad(1.0);  // the left finger closes by decreasing its angle: this opens it
  p.X_WO_guess = g.state.X_WO;
  p.maintained = g.contacts;
  p.allow_ipopt = false;
  p.fallback_on_penetration = false;
  const PoseResult newton = SolvePoseNewton(p);
  EXPECT_NE(newton.status, PoseStatus::kSolved);
  const PoseResult r = SolvePose(p);
  ASSERT_EQ(r.status, PoseStatus::kSolved) << r.message;
  EXPECT_NEAR(r.X_WO.translation().x, g.state.X_WO.translation().x, 1e-9);
  EXPECT_NEAR(r.X_WO.translation().y, g.state.X_WO.translation().y, 1e-9);
  EXPECT_NEAR(r.X_WO.angle_rad(), g.state.X_WO.angle_rad(), 1e-9);
}
}  // namespace
}  // namespace regrasp::mechanics
