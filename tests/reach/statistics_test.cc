#include "regrasp/reach/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "regrasp/base/check.h"

namespace regrasp::reach {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The t density, integrated by composite Simpson on [0, |t|]: a second method for the CDF.
double SimpsonTCdf(double t, int dof) {
  const double nu = dof;
  const double c = std::exp(std::lgamma((nu + 1) / 2) - std::lgamma(nu / 2)) / std::sqrt(nu * kPi);
  auto pdf = [&](double s) { return c * std::pow(1 + s * s / nu, -(nu + 1) / 2); };
  const int n = 20000;
  const double a = std::fabs(t);
  const double h = a / n;
  double sum = pdf(0) + pdf(a);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4 : 2) * pdf(i * h);
  const double half = sum * h / 3;
  return t >= 0 ? 0.5 + half : 0.5 - half;
}

// Quantiles agree with a printed t table (4 decimals) for the confidences a study uses.
TEST(StudentTTest, QuantilesMatchTable) {
  struct Row {
    double p;
    int dof;
    double t;
  };
  const Row rows[] = {{0.975, 1, 12.7062},  {0.975, 2, 4.3027},  {0.975, 3, 3.1824},
                      {0.975, 4, 2.7764},   {0.975, 5, 2.5706},  {0.975, 10, 2.2281},
                      {0.975, 19, 2.0930},  {0.975, 20, 2.0860}, {0.975, 30, 2.0423},
                      {0.975, 120, 1.9799}, {0.95, 1, 6.3138},   {0.95, 5, 2.0150},
                      {0.95, 10, 1.8125},   {0.995, 9, 3.2498},  {0.995, 19, 2.8609}};
  for (const Row& r : rows) {
    EXPECT_NEAR(StudentTQuantile(r.p, r.dof), r.t, 6e-5) << "p " << r.p << " dof " << r.dof;
    EXPECT_NEAR(StudentTQuantile(1 - r.p, r.dof), -r.t, 6e-5) << "lower tail, dof " << r.dof;
  }
}

// Closed-form quantiles: dof 1 is Cauchy, tan(pi (p - 1/2)); dof 2 is (2p - 1) / sqrt(2 p (1 - p)).
TEST(StudentTTest, QuantilesMatchClosedForms) {
  for (double p : {0.001, 0.05, 0.3, 0.5, 0.6, 0.9, 0.975, 0.999}) {
    const double cauchy = std::tan(kPi * (p - 0.5));
    EXPECT_NEAR(StudentTQuantile(p, 1), cauchy, 1e-11 * std::max(1.0, std::fabs(cauchy))) << p;
    const double two = (2 * p - 1) / std::sqrt(2 * p * (1 - p));
    EXPECT_NEAR(StudentTQuantile(p, 2), two, 1e-11 * std::max(1.0, std::fabs(two))) << p;
  }
}

// Many degrees of freedom approach the normal: t ~ z + (z^3 + z) / (4 dof) (Cornish-Fisher).
TEST(StudentTTest, LargeDofApproachesNormal) {
  const double z = 1.959963984540054;  // the normal 0.975 quantile
  const int dof = 100000;
  EXPECT_NEAR(StudentTQuantile(0.975, dof), z + (z * z * z + z) / (4.0 * dof), 1e-8);
}

// The closed-form CDF equals the numerically integrated density for odd and even dof.
TEST(StudentTTest, CdfMatchesIntegratedDensity) {
  for (int dof : {1, 2, 3, 4, 7, 12, 29, 60}) {
    for (double t : {-4.0, -1.3, -0.2, 0.0, 0.5, 1.0, 2.2, 6.0}) {
      EXPECT_NEAR(StudentTCdf(t, dof), SimpsonTCdf(t, dof), 1e-9) << "t " << t << " dof " << dof;
    }
  }
  EXPECT_DOUBLE_EQ(StudentTCdf(1.0, 1), 0.75);  // Cauchy: 1/2 + atan(1) / pi
  EXPECT_EQ(StudentTCdf(std::numeric_limits<double>::infinity(), 3), 1.0);
  EXPECT_EQ(StudentTCdf(-std::numeric_limits<double>::infinity(), 3), 0.0);
}

// Out-of-domain arguments are InputError, not a hang or NaN.
TEST(StudentTTest, RejectsBadArguments) {
  EXPECT_THROW(StudentTQuantile(0.0, 3), base::InputError);
  EXPECT_THROW(StudentTQuantile(1.0, 3), base::InputError);
  EXPECT_THROW(StudentTQuantile(std::nan(""), 3), base::InputError);
  EXPECT_THROW(StudentTQuantile(0.9, 0), base::InputError);
  EXPECT_THROW(StudentTCdf(1.0, 100001), base::InputError);
  EXPECT_THROW(StudentTCdf(std::nan(""), 3), base::InputError);
}

// {1..5}: mean 3, s = sqrt(2.5), t(0.975, 4) = 2.776445 -> half width 1.963243 (by hand).
TEST(MeanIntervalTest, HandComputedInterval) {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  const MeanInterval m = MeanConfidenceInterval(x);
  EXPECT_EQ(m.n, 5);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.lo, 3.0 - 1.963243161, 1e-8);
  EXPECT_NEAR(m.hi, 3.0 + 1.963243161, 1e-8);
  // 90 %: t(0.95, 4) = 2.1318 (table) -> half width 2.1318 * 0.707107.
  const MeanInterval m90 = MeanConfidenceInterval(x, 0.90);
  EXPECT_NEAR(m90.hi - m90.mean, 2.1318 * std::sqrt(2.5 / 5), 1e-4);
}

// Two values: dof 1, half width = 12.7062 * |a - b| / 2 (s = |a - b| / sqrt 2, / sqrt 2).
TEST(MeanIntervalTest, TwoValuesUseOneDegreeOfFreedom) {
  const std::vector<double> x = {0.2, 0.4};
  const MeanInterval m = MeanConfidenceInterval(x);
  EXPECT_NEAR(m.mean, 0.3, 1e-15);
  EXPECT_NEAR(m.hi - m.mean, 12.7062 * 0.1, 1e-5);
  EXPECT_NEAR(m.mean - m.lo, 12.7062 * 0.1, 1e-5);
}

// Equal values give a zero-width interval; shifting the data shifts the interval only.
TEST(MeanIntervalTest, ConstantAndShiftedData) {
  const std::vector<double> c(7, 0.625);
  const MeanInterval m = MeanConfidenceInterval(c);
  EXPECT_EQ(m.lo, 0.625);
  EXPECT_EQ(m.hi, 0.625);
  const std::vector<double> a = {0.1, 0.5, 0.3, 0.9}, b = {10.1, 10.5, 10.3, 10.9};
  const MeanInterval ma = MeanConfidenceInterval(a), mb = MeanConfidenceInterval(b);
  EXPECT_NEAR(mb.hi - mb.lo, ma.hi - ma.lo, 1e-12);
  EXPECT_NEAR(mb.mean - ma.mean, 10.0, 1e-12);
}

// Fewer than two values, non-finite values and confidences outside (0, 1) are refused.
TEST(MeanIntervalTest, RejectsBadInput) {
  EXPECT_THROW(MeanConfidenceInterval(std::vector<double>{1.0}), base::InputError);
  EXPECT_THROW(MeanConfidenceInterval(std::vector<double>{}), base::InputError);
  EXPECT_THROW(MeanConfidenceInterval(std::vector<double>{1.0, std::nan("")}), base::InputError);
  EXPECT_THROW(MeanConfidenceInterval(std::vector<double>{1.0, 2.0}, 1.0), base::InputError);
  EXPECT_THROW(MeanConfidenceInterval(std::vector<double>{1.0, 2.0}, 0.0), base::InputError);
}

// x = {1.1, 2.2, 3.3} all below y = {4.4, 5.5}: U = 0, one of C(5, 3) = 10 splits is as
// extreme -> exact p = 2/10. Normal: mean 3, var 3*2*6/12 = 3, z = -(3 - 0.5)/sqrt 3 = -1.4434,
// p = 2 (1 - Phi(1.4434)) = 0.14891 (normal table).
TEST(MannWhitneyTest, SeparatedSamplesByHand) {
  const std::vector<double> x = {1.1, 2.2, 3.3}, y = {4.4, 5.5};
  const RankTest exact = MannWhitneyU(x, y, RankMethod::kExact);
  EXPECT_EQ(exact.u, 0.0);
  EXPECT_EQ(exact.n1, 3);
  EXPECT_EQ(exact.n2, 2);
  EXPECT_TRUE(exact.exact);
  EXPECT_NEAR(exact.p_two_sided, 0.2, 1e-15);
  const RankTest normal = MannWhitneyU(x, y, RankMethod::kNormal);
  EXPECT_FALSE(normal.exact);
  EXPECT_NEAR(normal.z, -2.5 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(normal.p_two_sided, 0.14891, 1e-5);
}

// x = {3, 5, 7}, y = {1, 2, 4, 6}: U = 2 + 3 + 4 = 9 of 12. By symmetry P(U >= 9) = P(U <= 3):
// the partitions of u = 0..3 into at most 3 parts <= 4 number 1 + 1 + 2 + 3 = 7 of C(7, 3) = 35,
// so p = 14/35 = 0.4. Swapping the samples gives U = 3 and the same p.
TEST(MannWhitneyTest, InterleavedSamplesByHand) {
  const std::vector<double> x = {3, 5, 7}, y = {1, 2, 4, 6};
  const RankTest r = MannWhitneyU(x, y);
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.u, 9.0);
  EXPECT_NEAR(r.p_two_sided, 0.4, 1e-15);
  const RankTest s = MannWhitneyU(y, x);
  EXPECT_EQ(s.u, 3.0);
  EXPECT_NEAR(s.p_two_sided, 0.4, 1e-15);
  EXPECT_NEAR(s.z, -r.z, 1e-15);
}

// Ties: x = {1, 2, 2}, y = {2, 3}. Mid-ranks 1 | 3 3 3 | 5; R_x = 7, U = 1. The 10 splits of
// {1, 3, 3, 3, 5} give R = 7 three times, 9 four times, 11 three times, so p = 2 * 3/10 = 0.6.
// Normal with tie correction: var = 3*2/12 (6 - 24/20) = 2.4, z = -(2 - 0.5)/sqrt 2.4 = -0.96825,
// p = 2 (1 - Phi(0.96825)) = 0.33292.
TEST(MannWhitneyTest, TiesByHand) {
  const std::vector<double> x = {1, 2, 2}, y = {2, 3};
  const RankTest exact = MannWhitneyU(x, y, RankMethod::kExact);
  EXPECT_EQ(exact.u, 1.0);
  EXPECT_NEAR(exact.p_two_sided, 0.6, 1e-15);
  const RankTest normal = MannWhitneyU(x, y, RankMethod::kNormal);
  EXPECT_NEAR(normal.z, -1.5 / std::sqrt(2.4), 1e-12);
  EXPECT_NEAR(normal.p_two_sided, 0.33292, 1e-5);
}

// All values equal: U = n1 n2 / 2, z = 0, p = 1 for both methods.
TEST(MannWhitneyTest, AllTied) {
  const std::vector<double> x = {0.5, 0.5, 0.5}, y = {0.5, 0.5};
  for (RankMethod m : {RankMethod::kExact, RankMethod::kNormal}) {
    const RankTest r = MannWhitneyU(x, y, m);
    EXPECT_EQ(r.u, 3.0);
    EXPECT_EQ(r.z, 0.0);
    EXPECT_NEAR(r.p_two_sided, 1.0, 1e-15);
  }
}

// Without ties the exact p equals the classical table computed by the recursion
// f(m, n, u) = f(m - 1, n, u - n) + f(m, n - 1, u) (Mann & Whitney 1947), a second method.
TEST(MannWhitneyTest, ExactMatchesClassicalRecursion) {
  std::function<double(int, int, int)> f = [&](int m, int n, int u) -> double {
    if (u < 0) return 0;
    if (m == 0 || n == 0) return u == 0 ? 1 : 0;
    return f(m - 1, n, u - n) + f(m, n - 1, u);
  };
  // x takes every third of 0..(3m-1), y the rest: no ties, U by counting.
  for (int m : {2, 4, 6}) {
    std::vector<double> x, y;
    for (int i = 0; i < 3 * m; ++i) (i % 3 == 1 ? x : y).push_back(i + 0.25 * (i % 2));
    double u = 0;
    for (double a : x)
      for (double b : y) u += a > b ? 1 : 0;
    const int n1 = static_cast<int>(x.size()), n2 = static_cast<int>(y.size());
    double total = 0, below = 0, above = 0;
    for (int k = 0; k <= n1 * n2; ++k) {
      const double c = f(n1, n2, k);
      total += c;
      if (k <= u) below += c;
      if (k >= u) above += c;
    }
    const RankTest r = MannWhitneyU(x, y, RankMethod::kExact);
    EXPECT_EQ(r.u, u) << "m " << m;
    EXPECT_NEAR(r.p_two_sided, std::min(1.0, 2 * std::min(below, above) / total), 1e-13) << m;
  }
}

// Moderate n (15 + 15, no ties): the exact and the normal p agree to 0.01 over a range of
// shifts, and both fall as the shift grows.
TEST(MannWhitneyTest, ExactAndNormalAgreeForModerateN) {
  double previous = 2.0;
  for (double shift : {0.0, 0.15, 0.3, 0.45, 0.6}) {
    std::vector<double> x, y;
    for (int i = 0; i < 15; ++i) {
      x.push_back(std::fmod(0.6180339887 * (i + 1), 1.0) + shift);
      y.push_back(std::fmod(0.7548776662 * (i + 1), 1.0));
    }
    const RankTest e = MannWhitneyU(x, y, RankMethod::kExact);
    const RankTest n = MannWhitneyU(x, y, RankMethod::kNormal);
    EXPECT_EQ(e.u, n.u);
    EXPECT_NEAR(e.p_two_sided, n.p_two_sided, 0.01) << "shift " << shift;
    EXPECT_LE(e.p_two_sided, previous) << "shift " << shift;
    previous = e.p_two_sided;
  }
  EXPECT_LT(previous, 0.01);
}

// kAuto is exact up to kExactRankLimit values in all and normal beyond; large samples far apart
// give a tiny p, and U counts every pair.
TEST(MannWhitneyTest, AutoChoosesByTotalSize) {
  std::vector<double> x(30), y(30);
  for (int i = 0; i < 30; ++i) x[i] = i, y[i] = i + 0.5;
  EXPECT_TRUE(MannWhitneyU(x, y).exact);
  x.push_back(100);
  const RankTest r = MannWhitneyU(x, y);
  EXPECT_FALSE(r.exact);
  // x_i > y_j iff i > j for the first 30 (i > j + 0.5), plus 30 pairs for the 100.
  EXPECT_EQ(r.u, 30 * 29 / 2 + 30);
  std::vector<double> a(200), b(200);
  for (int i = 0; i < 200; ++i) a[i] = i, b[i] = i + 1000;
  const RankTest far = MannWhitneyU(a, b);
  EXPECT_EQ(far.u, 0);
  EXPECT_LT(far.p_two_sided, 1e-60);
}

// Empty samples, non-finite values and an exact test too large to count are InputError.
TEST(MannWhitneyTest, RejectsBadInput) {
  const std::vector<double> ok = {1, 2};
  EXPECT_THROW(MannWhitneyU(std::vector<double>{}, ok), base::InputError);
  EXPECT_THROW(MannWhitneyU(ok, std::vector<double>{}), base::InputError);
  EXPECT_THROW(MannWhitneyU(ok, std::vector<double>{1, std::nan("")}), base::InputError);
  EXPECT_THROW(
      MannWhitneyU(std::vector<double>(61, 1.0), std::vector<double>(60, 2.0), RankMethod::kExact),
      base::InputError);
}

// Median by hand: odd and even counts, unsorted input, ties; empty or non-finite is bad input.
TEST(MedianTest, ByHand) {
  EXPECT_EQ(Median(std::vector<double>{3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median(std::vector<double>{4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(Median(std::vector<double>{5.0}), 5.0);
  EXPECT_EQ(Median(std::vector<double>{1.0, 1.0, 7.0, 7.0}), 4.0);
  EXPECT_THROW(Median(std::vector<double>{}), base::InputError);
  EXPECT_THROW(Median(std::vector<double>{1.0, std::nan("")}), base::InputError);
}

}  // namespace
}  // namespace regrasp::reach
