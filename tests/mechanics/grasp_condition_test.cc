#include "regrasp/mechanics/grasp_condition.h"

#include <gtest/gtest.h>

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
    EXPECT_EQ(ToString(g.condition), ToString(c.condition)) << c.name << " margin " << g.form_closure_margin
                                                            << " rank " << g.rank_ratio << " residual "
                                                            << g.balance_residual;
  }
}

// Margins are far from the thresholds on clear cases: no flip from round-off.
TEST_P(GraspConditionTest, MarginsAreClear) {
  for (const auto& c : testing::Catalogue()) {
    const GraspClassification g = ClassifyGrasp(WrenchMatrix(c.contacts, c.p_WOo), c.g_ext, c.length_scale, GetParam());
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
      const GraspClassification g = ClassifyGrasp(WrenchMatrix(contacts, c.p_WOo), c.g_ext, c.length_scale, GetParam());
      EXPECT_EQ(g.condition, c.condition) << c.name << " perturbation " << k;
    }
  }
}

// No contacts: unstable.
TEST_P(GraspConditionTest, NoContacts) {
  EXPECT_EQ(ClassifyGrasp(Eigen::Matrix3Xd(3, 0), {0, -1}, 1.0, GetParam()).condition, GraspCondition::kUnstable);
}

INSTANTIATE_TEST_SUITE_P(Backends, GraspConditionTest,
                         ::testing::Values(LpBackend::kClp, LpBackend::kEnumeration),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// The condition names are the docs/formats.md §2 strings.
TEST(GraspConditionNames, MatchFormats) {
  EXPECT_EQ(ToString(GraspCondition::kFormClosure), "form_closure");
  EXPECT_EQ(ToString(GraspCondition::kForceClosure), "force_closure");
  EXPECT_EQ(ToString(GraspCondition::kUnstable), "unstable");
}

}  // namespace
}  // namespace regrasp::mechanics
