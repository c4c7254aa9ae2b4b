#include "regrasp/mechanics/object_motion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "mechanics/mechanics_catalogue.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

class ObjectMotionTest : public ::testing::TestWithParam<LpBackend> {};

// Every catalogue motion gets its hand-worked status and forces; maintained and broken
// partition the contacts, and every contact with a positive force is maintained.
TEST_P(ObjectMotionTest, CatalogueMotions) {
  for (const auto& c : testing::Catalogue()) {
    const Eigen::Matrix3Xd W = WrenchMatrix(c.contacts, c.p_WOo);
    for (const auto& m : c.motions) {
      const Eigen::VectorXd v =
          Eigen::Map<const Eigen::VectorXd>(m.normal_velocity.data(), m.normal_velocity.size());
      const ObjectMotion r = SolveObjectMotion(W, c.g_ext, v, GetParam());
      ASSERT_EQ(ToString(r.status), ToString(m.status)) << c.name << " " << r.lp.message;
      EXPECT_EQ(r.lp.backend, GetParam());
      if (r.status != MotionStatus::kStable) continue;
      ASSERT_EQ(r.c.size(), W.cols());
      EXPECT_LT((W * r.c + ExternalWrench(c.g_ext)).norm(), 1e-9) << c.name;
      EXPECT_GE(r.c.minCoeff(), 0.0) << c.name;
      if (m.c) {
        for (int i = 0; i < W.cols(); ++i)
          EXPECT_NEAR(r.c(i), (*m.c)[i], 1e-9) << c.name << " contact " << i;
      }
      if (m.nu) {
        // The laziest motion may trade 1e-9 (1 + |best|) of gravity work for less motion
        // (object_motion.cc, kLazyAllowance): nu is exact to a few 1e-9.
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.nu(k), (*m.nu)[k], 1e-8) << c.name << " nu " << k;
      }
      if (m.maintained) {
        EXPECT_EQ(r.maintained, *m.maintained) << c.name;
      }
      // The motion never penetrates: W^T nu >= J_n qdot, tight exactly on the maintained.
      const Eigen::VectorXd slack = W.transpose() * r.nu - v;
      EXPECT_GE(slack.minCoeff(), -1e-9) << c.name;
      EXPECT_EQ(r.maintained.size() + r.broken.size(), static_cast<std::size_t>(W.cols()));
      for (int i = 0; i < W.cols(); ++i) {
        if (r.c(i) > 1e-9) {
          EXPECT_TRUE(std::find(r.maintained.begin(), r.maintained.end(), i) != r.maintained.end())
              << c.name;
        }
      }
    }
  }
}

// An object touched by nothing falls.
TEST_P(ObjectMotionTest, NoContactsLosesStability) {
  const ObjectMotion r =
      SolveObjectMotion(Eigen::Matrix3Xd(3, 0), {0, -1}, Eigen::VectorXd(0), GetParam());
  EXPECT_EQ(r.status, MotionStatus::kLosesStability);
}

INSTANTIATE_TEST_SUITE_P(Backends, ObjectMotionTest,
                         ::testing::Values(LpBackend::kClp, LpBackend::kEnumeration),
                         [](const auto& info) { return std::string(ToString(info.param)); });

// Clp and enumeration agree on the status and optimal value of the motion LP over seeded
// random 3-5 contact grasps and random joint velocities.
TEST(ObjectMotionAgreement, BackendsAgreeOnRandomGrasps) {
  std::mt19937_64 rng(20261212);
  auto u = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  };
  int stable = 0, lost = 0, inadmissible = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 3 + static_cast<int>(rng() % 3);
    std::vector<contact::Contact> contacts;
    for (int i = 0; i < n; ++i) {
      const double a = u(-geometry::kPi, geometry::kPi);
      const double b = u(-geometry::kPi, geometry::kPi);
      contacts.push_back(testing::At(2 * std::cos(a), 2 * std::sin(a), std::cos(b), std::sin(b)));
    }
    const Eigen::Matrix3Xd W = WrenchMatrix(contacts, {0, 0});
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = u(-1, 1);
    const ObjectMotion a = SolveObjectMotion(W, {0, -1}, v, LpBackend::kClp);
    const ObjectMotion b = SolveObjectMotion(W, {0, -1}, v, LpBackend::kEnumeration);
    ASSERT_EQ(a.status, b.status) << "trial " << trial;
    if (a.status == MotionStatus::kStable) {
      ++stable;
      EXPECT_NEAR(v.dot(a.c), v.dot(b.c), 1e-8 * (1 + std::abs(v.dot(a.c)))) << "trial " << trial;
    } else if (a.status == MotionStatus::kLosesStability) {
      ++lost;
    } else {
      ++inadmissible;
    }
  }
  // The random family exercises all three outcomes.
  EXPECT_GT(stable, 20);
  EXPECT_GT(lost, 20);
  EXPECT_GT(inadmissible, 20);
}

}  // namespace
}  // namespace regrasp::mechanics
