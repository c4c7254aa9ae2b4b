#include "regrasp/mechanics/grasp_condition.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <vector>

#include "mechanics/mechanics_catalogue.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

class GraspConditionTest : public ::testing::TestWithParam<LpBackend> {};

// Every catalogue case gets its hand-worked grasp condition on this backend.
TEST_P(GraspConditionTest, CatalogueConditions) {
  for (const auto& c : testing::Catalogue()) {
    const Eigen::Matrix3Xd W = WrenchMatrix(c.contacts, c.p_WOo);
    const GraspClassification g = ClassifyGrasp(W, c.g_ext, c.length_scale, GetParam());
    EXPECT_EQ(ToString(g.condition), ToString(c.condition))
        << c.name << " margin " << g.form_closure_margin << " rank " << g.rank_ratio << " residual "
        << g.balance_residual;
  }
}

// Margins are far from the thresholds on clear cases: no flip from round-off.
TEST_P(GraspConditionTest, MarginsAreClear) {
  for (const auto& c : testing::Catalogue()) {
    const GraspClassification g =
        ClassifyGrasp(WrenchMatrix(c.contacts, c.p_WOo), c.g_ext, c.length_scale, GetParam());
    if (c.condition == GraspCondition::kFormClosure) {
      EXPECT_GT(g.form_closure_margin, 1e-3) << c.name;
    }
    if (c.condition == GraspCondition::kForceClosure) {
      EXPECT_LT(g.balance_residual, 1e-12) << c.name;
      EXPECT_GT(g.rank_ratio, 1e-3) << c.name;
    }
  }
}

// Perturbing a clear case by 1e-12 (positions and normals) never changes its condition.
TEST_P(GraspConditionTest, RoundOffDoesNotFlip) {
  for (const auto& c : testing::Catalogue()) {
    if (c.name == "near_parallel_normals") continue;  // degenerate by construction
    for (int k = 0; k < 20; ++k) {
      auto contacts = c.contacts;
      for (std::size_t i = 0; i < contacts.size(); ++i) {
        const double d = 1e-12 * (((k * 7 + static_cast<int>(i) * 13) % 5) - 2);
        contacts[i].p_WC.x += d * c.length_scale;
        contacts[i].n_C_W.y += d;
      }
      const GraspClassification g =
          ClassifyGrasp(WrenchMatrix(contacts, c.p_WOo), c.g_ext, c.length_scale, GetParam());
      EXPECT_EQ(g.condition, c.condition) << c.name << " perturbation " << k;
    }
  }
}

// No contacts: unstable.
TEST_P(GraspConditionTest, NoContacts) {
  EXPECT_EQ(ClassifyGrasp(Eigen::Matrix3Xd(3, 0), {0, -1}, 1.0, GetParam()).condition,
            GraspCondition::kUnstable);
}

INSTANTIATE_TEST_SUITE_P(Backends, GraspConditionTest,
                         ::testing::Values(LpBackend::kClp, LpBackend::kEnumeration),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// Three contacts are classified in closed form (c = Ws^-1 (-g) and the tipped balances). The
// reference is the definition itself, by Clp: force closure iff W c = -g and W c = -g +-
// kTorqueMargin |g|_1 e_theta (moment row over the length scale) all have solutions c >= 0.
// 3,000 seeded random three-contact grasps (contacts on a unit circle, inward-ish normals);
// cases within 1e-6 of a threshold are skipped (no decision on a float tie).
TEST(GraspConditionThreeContacts, ClosedFormMatchesTheLps) {
  std::mt19937_64 rng(20261221);
  auto unit = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const geometry::Vec2 g{0.0, -1.0};
  const double L = 2.0;
  int stable = 0, unstable = 0, compared = 0;
  for (int k = 0; k < 3000; ++k) {
    std::vector<contact::Contact> contacts(3);
    for (auto& c : contacts) {
      const double a = 2.0 * geometry::kPi * unit();
      const double tilt = 1.2 * (unit() - 0.5);
      c.p_WC = {L * std::cos(a), L * std::sin(a)};
      c.n_C_W = {-std::cos(a + tilt), -std::sin(a + tilt)};
    }
    const Eigen::Matrix3Xd W = WrenchMatrix(contacts, {0.0, 0.0});
    Eigen::Matrix3d Ws = W;
    Ws.row(2) /= L;
    const Eigen::VectorXd sv =
        Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(Ws)).singularValues();
    const double ratio = sv(2) / sv(0);
    if (std::abs(ratio - kRankTolerance) < 1e-6) continue;
    bool reference = ratio > kRankTolerance;
    if (reference) {
      const Eigen::Vector3d c = Ws.fullPivLu().solve(-ExternalWrench(g));
      const Eigen::Vector3d t = Ws.fullPivLu().solve(Eigen::Vector3d(0.0, 0.0, kTorqueMargin));
      if (((c - t.cwiseAbs()).array().abs() < 1e-6 * (1.0 + c.cwiseAbs().maxCoeff())).any())
        continue;
      for (double torque : {0.0, kTorqueMargin, -kTorqueMargin}) {
        Eigen::Vector3d b = -ExternalWrench(g);
        b(2) += torque;
        const LpResult r = SolveLp(LinearProgram{Eigen::VectorXd::Zero(3), Ws, b}, LpBackend::kClp);
        reference = reference && r.status == LpStatus::kOptimal;
      }
    }
    const GraspClassification got = ClassifyGrasp(W, g, L, LpBackend::kEnumeration);
    EXPECT_EQ(got.condition == GraspCondition::kForceClosure, reference) << "grasp " << k;
    EXPECT_NE(got.condition, GraspCondition::kFormClosure)
        << "grasp " << k;  // three cannot span R^3
    ++compared;
    (reference ? stable : unstable) += 1;
  }
  EXPECT_GE(compared, 2900);
  EXPECT_GE(stable, 100);
  EXPECT_GE(unstable, 100);
}

// The condition names are the docs/formats.md §2 strings.
TEST(GraspConditionNames, MatchFormats) {
  EXPECT_EQ(ToString(GraspCondition::kFormClosure), "form_closure");
  EXPECT_EQ(ToString(GraspCondition::kForceClosure), "force_closure");
  EXPECT_EQ(ToString(GraspCondition::kUnstable), "unstable");
}

// ParseGraspCondition reads back exactly the three names, nothing else (not a prefix, not
// another case).
TEST(GraspConditionNames, ParseIsTheInverseOfToString) {
  for (GraspCondition c :
       {GraspCondition::kFormClosure, GraspCondition::kForceClosure, GraspCondition::kUnstable}) {
    EXPECT_EQ(ParseGraspCondition(ToString(c)), c);
  }
  EXPECT_EQ(ParseGraspCondition("form"), std::nullopt);
  EXPECT_EQ(ParseGraspCondition("Form_Closure"), std::nullopt);
  EXPECT_EQ(ParseGraspCondition(""), std::nullopt);
  EXPECT_EQ(ParseGraspCondition("unstable "), std::nullopt);
}

}  // namespace
}  // namespace regrasp::mechanics
