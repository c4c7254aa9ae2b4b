#include "regrasp/mechanics/contact_forces.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "mechanics/mechanics_catalogue.h"
#include "regrasp/mechanics/wrench.h"

namespace regrasp::mechanics {
namespace {

// Independent reference: Dykstra's alternating projections of the origin onto the affine set
// {W c = b} and the orthant {c >= 0} converge to the point of their intersection nearest the
// origin — the minimum-norm non-negative balance.
Eigen::VectorXd DykstraMinNorm(const Eigen::Matrix3Xd& W, const Eigen::Vector3d& b,
                               int iterations) {
  const Eigen::MatrixXd pinv = W.completeOrthogonalDecomposition().pseudoInverse();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(W.cols());
  Eigen::VectorXd p = x, q = x;
  for (int k = 0; k < iterations; ++k) {
    const Eigen::VectorXd y0 = x + p;
    const Eigen::VectorXd y = y0 - pinv * (W * y0 - b);  // onto the affine set
    p = y0 - y;
    const Eigen::VectorXd z0 = y + q;
    const Eigen::VectorXd z = z0.cwiseMax(0.0);  // onto the orthant
    q = z0 - z;
    x = z;
  }
  return x;
}

// Every catalogue case's hand-worked minimum-norm forces (or that none exist).
TEST(ContactForcesTest, CatalogueForces) {
  for (const auto& c : testing::Catalogue()) {
    const Eigen::Matrix3Xd W = WrenchMatrix(c.contacts, c.p_WOo);
    const auto f = MinNormBalancingForces(W, c.g_ext);
    ASSERT_EQ(f.has_value(), c.forces.has_value()) << c.name;
    if (!f) continue;
    for (int i = 0; i < W.cols(); ++i)
      EXPECT_NEAR(f->c(i), (*c.forces)[i], 1e-9) << c.name << " contact " << i;
    EXPECT_LT(f->relative_residual, 1e-12) << c.name;
  }
}

// Three independent contacts: the thesis' c = -W^-1 g_ext exactly.
TEST(ContactForcesTest, ThreeContactsEqualThesisFormula) {
  const auto c = testing::Catalogue()[5];  // three_contacts_tilted_gravity
  ASSERT_EQ(c.name, "three_contacts_tilted_gravity");
  const Eigen::Matrix3Xd W = WrenchMatrix(c.contacts, c.p_WOo);
  const Eigen::Vector3d thesis = -Eigen::Matrix3d(W).inverse() * ExternalWrench(c.g_ext);
  const auto f = MinNormBalancingForces(W, c.g_ext);
  ASSERT_TRUE(f);
  EXPECT_LT((f->c - thesis).norm(), 1e-12);
}

// Four contacts of rank 3: the thesis' c = -W^+ g + N k with the smallest |k| making c >= 0 is the
// minimum-norm balance too (W^+ g is orthogonal to N), so the two computations agree.
TEST(ContactForcesTest, FourContactThesisFormulaAgrees) {
  const auto c = testing::Catalogue()[6];  // four_contacts
  ASSERT_EQ(c.name, "four_contacts");
  const Eigen::Matrix3Xd W = WrenchMatrix(c.contacts, c.p_WOo);
  const Eigen::Vector3d b = -ExternalWrench(c.g_ext);
  const Eigen::VectorXd base = W.completeOrthogonalDecomposition().pseudoInverse() * b;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(W);
  const Eigen::VectorXd N = lu.kernel().col(0);
  // Smallest |k| making base + N k >= 0.
  double lo = -1e300, hi = 1e300;
  for (int i = 0; i < 4; ++i) {
    if (N(i) > 0) lo = std::max(lo, -base(i) / N(i));
    if (N(i) < 0) hi = std::min(hi, -base(i) / N(i));
  }
  ASSERT_LE(lo, hi);
  const double k = (lo <= 0 && 0 <= hi) ? 0.0 : (std::abs(lo) < std::abs(hi) ? lo : hi);
  const Eigen::VectorXd thesis = base + N * k;
  EXPECT_LT((W * thesis - b).norm(), 1e-12);
  const auto f = MinNormBalancingForces(W, c.g_ext);
  ASSERT_TRUE(f);
  EXPECT_LT((f->c - thesis).norm(), 1e-12)
      << "thesis " << thesis.transpose() << " min-norm " << f->c.transpose();
}

// Five contacts: an LP's vertex of {W c = -g, c >= 0} (as the thesis chose its two null-space
// coefficients) is a balance, but not in general the minimum-norm one.
TEST(ContactForcesTest, FiveContactVertexBalanceDiffers) {
  const auto c = testing::Catalogue()[7];  // five_contacts
  ASSERT_EQ(c.name, "five_contacts");
  const Eigen::Matrix3Xd W = WrenchMatrix(c.contacts, c.p_WOo);
  // A vertex solution: contacts 0, 1 and 2 carry it (c3 from the x row forces c2 = c3 = 0 ...),
  // here the palm-only vertex (0.5, 0.5, 0, 0, 0), which balances g exactly.
  Eigen::VectorXd vertex(5);
  vertex << 0.5, 0.5, 0, 0, 0;
  EXPECT_LT((W * vertex + ExternalWrench(c.g_ext)).norm(), 1e-12);
  const auto f = MinNormBalancingForces(W, c.g_ext);
  ASSERT_TRUE(f);
  EXPECT_LT(f->c.norm(), vertex.norm() - 1e-3);  // 1/sqrt(3) = 0.577 < 0.707
}

// On seeded random 3-7 contact balances the enumeration matches Dykstra's projection to 1e-6,
// balances g_ext to 1e-9 relative, and is non-negative.
TEST(ContactForcesTest, MatchesDykstraOnRandomBalances) {
  std::mt19937_64 rng(77);
  auto u = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
  };
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + static_cast<int>(rng() % 5);
    std::vector<contact::Contact> contacts;
    for (int i = 0; i < n; ++i) {
      const double a = u(-geometry::kPi, geometry::kPi);
      // Normals point roughly inward so that balances are common.
      const double b = a + geometry::kPi + u(-1.2, 1.2);
      contacts.push_back(testing::At(2 * std::cos(a), 2 * std::sin(a), std::cos(b), std::sin(b)));
    }
    const Eigen::Matrix3Xd W = WrenchMatrix(contacts, {0, 0});
    const geometry::Vec2 g{u(-0.5, 0.5), -1.0};
    const auto f = MinNormBalancingForces(W, g);
    if (!f) continue;
    ++compared;
    EXPECT_LT(f->relative_residual, 1e-9);
    EXPECT_GE(f->c.minCoeff(), 0.0);
    const Eigen::VectorXd ref = DykstraMinNorm(W, -ExternalWrench(g), 200000);
    EXPECT_LT((f->c - ref).norm(), 1e-6 * (1 + ref.norm())) << "trial " << trial << "\n"
                                                            << f->c.transpose() << "\n"
                                                            << ref.transpose();
  }
  EXPECT_GT(compared, 100);
}

}  // namespace
}  // namespace regrasp::mechanics
