#include "regrasp/mechanics/lp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "lp_catalogue.h"
#include "regrasp/base/check.h"

namespace regrasp::mechanics {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using lp_catalogue::LpCase;
using lp_catalogue::LpCatalogue;
using lp_catalogue::Mat;
using lp_catalogue::PlanarContact;
using lp_catalogue::Vec;

// Relative tolerance of every check against a hand value or between backends.
constexpr double kTol = 1e-9;
constexpr std::array kBackends = {LpBackend::kClp, LpBackend::kEnumeration};

const std::vector<LpCase>& Catalogue() {
  static const std::vector<LpCase> cases = LpCatalogue();
  return cases;
}

double RelativeScale(double value) { return std::max(1.0, std::abs(value)); }

// Checks that `r` is a well-formed optimal answer of `lp`: x >= 0, A x = b to kTol relative to
// the row's magnitude, objective = cost^T x, basis sorted and in range, and non-basic x_j = 0.
void ExpectValidOptimum(const LinearProgram& lp, const LpResult& r) {
  const auto m = lp.A_eq.rows();
  const auto n = lp.A_eq.cols();
  ASSERT_EQ(r.status, LpStatus::kOptimal) << r.message;
  ASSERT_EQ(r.x.size(), n);
  EXPECT_TRUE(r.message.empty());
  EXPECT_GE(r.x.minCoeff(), 0.0);
  const VectorXd residual = lp.A_eq * r.x - lp.b_eq;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double scale = std::max({std::abs(lp.b_eq(i)), lp.A_eq.row(i).cwiseAbs().dot(r.x),
                                   lp.A_eq.row(i).cwiseAbs().maxCoeff()});
    EXPECT_LE(std::abs(residual(i)), kTol * scale) << "row " << i;
  }
  const double objective = lp.cost.dot(r.x);
  EXPECT_NEAR(r.objective, objective, 1e-12 * RelativeScale(objective));
  EXPECT_TRUE(std::is_sorted(r.basis.begin(), r.basis.end()));
  EXPECT_TRUE(std::adjacent_find(r.basis.begin(), r.basis.end()) == r.basis.end());
  EXPECT_LE(static_cast<Eigen::Index>(r.basis.size()), std::min(m, n));
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!std::binary_search(r.basis.begin(), r.basis.end(), static_cast<int>(j))) {
      EXPECT_EQ(r.x(j), 0.0) << "non-basic column " << j;
    }
  }
}

// Checks `r` against the case's hand answer.
void ExpectMatchesCase(const LpCase& c, const LpResult& r) {
  ASSERT_EQ(r.status, c.status) << ToString(r.status) << " vs " << ToString(c.status) << ": "
                                << r.message;
  if (c.status != LpStatus::kOptimal) {
    EXPECT_EQ(r.x.size(), 0);
    EXPECT_TRUE(r.basis.empty());
    EXPECT_TRUE(r.message.empty());
    return;
  }
  ExpectValidOptimum(c.lp, r);
  EXPECT_NEAR(r.objective, c.objective, kTol * RelativeScale(c.objective));
  if (c.x.size() > 0) {
    ASSERT_EQ(r.x.size(), c.x.size());
    for (Eigen::Index j = 0; j < c.x.size(); ++j)
      EXPECT_NEAR(r.x(j), c.x(j), kTol * RelativeScale(c.x(j))) << "x_" << j;
  }
  if (!c.basis.empty()) {
    EXPECT_EQ(r.basis, c.basis);
  }
}

// Statuses agree and, when optimal, objectives agree to kTol relative.
void ExpectBackendsAgree(const LpResult& clp, const LpResult& enumeration) {
  ASSERT_EQ(clp.status, enumeration.status)
      << "clp: " << ToString(clp.status) << " " << clp.message
      << ", enumeration: " << ToString(enumeration.status) << " " << enumeration.message;
  if (clp.status == LpStatus::kOptimal) {
    EXPECT_NEAR(clp.objective, enumeration.objective, kTol * RelativeScale(enumeration.objective));
  }
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

bool SameResult(const LpResult& a, const LpResult& b) {
  if (a.status != b.status || a.backend != b.backend || !SameBits(a.objective, b.objective) ||
      a.basis != b.basis || a.message != b.message || a.x.size() != b.x.size())
    return false;
  for (Eigen::Index j = 0; j < a.x.size(); ++j)
    if (!SameBits(a.x(j), b.x(j))) return false;
  return true;
}

// ----- Seeded random LPs ----------------------------------------------------------------------

// Our own uniform mapping (std::uniform_real_distribution differs between standard libraries):
// the top 53 bits of the generator as a double in [0, 1).
double Unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double Uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * Unit(rng); }
int UniformInt(std::mt19937_64& rng, int lo, int hi) {
  return lo + static_cast<int>(Unit(rng) * (hi - lo + 1));
}

enum class RandomKind {
  kFeasibleContinuous,  // A in [-1, 1], b = A x0 with x0 >= 0 (a third of x0 zero), cost in [-1, 1]
  kRandomRhs,           // A, b, cost in [-1, 1]
  kFeasibleInteger,     // A in {-2..2}, x0 in {0..2}, cost in {-2..2}: ties and degeneracy
  kFeasiblePositiveCost,  // as kFeasibleContinuous with cost in [0, 1]: always bounded
  kRandomGrasp,           // contacts on the sides of a square, gravity, cost -1 or in [-1, 1]
};
constexpr int kRandomKinds = 5;

LinearProgram RandomLp(std::mt19937_64& rng, RandomKind kind) {
  constexpr int m = 3;
  const int n = UniformInt(rng, 1, 8);
  LinearProgram lp{VectorXd(n), MatrixXd(m, n), VectorXd(m)};
  if (kind == RandomKind::kRandomGrasp) {
    std::vector<PlanarContact> contacts;
    for (int j = 0; j < n; ++j) {
      const int side = UniformInt(rng, 0, 3);
      const double t = Uniform(rng, -1.0, 1.0);
      switch (side) {
        case 0:
          contacts.push_back({{-1.0, t}, {1.0, 0.0}});
          break;
        case 1:
          contacts.push_back({{1.0, t}, {-1.0, 0.0}});
          break;
        case 2:
          contacts.push_back({{t, -1.0}, {0.0, 1.0}});
          break;
        default:
          contacts.push_back({{t, 1.0}, {0.0, -1.0}});
          break;
      }
    }
    const Eigen::Vector2d p_cg(Uniform(rng, -0.5, 0.5), Uniform(rng, -0.5, 0.5));
    const bool max_force = Unit(rng) < 0.5;
    for (int j = 0; j < n; ++j) lp.cost(j) = max_force ? -1.0 : Uniform(rng, -1.0, 1.0);
    return lp_catalogue::ObjectMotionLp(p_cg, contacts, lp_catalogue::kUnitGravity, lp.cost);
  }
  const bool integer = kind == RandomKind::kFeasibleInteger;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j)
      lp.A_eq(i, j) = integer ? UniformInt(rng, -2, 2) : Uniform(rng, -1.0, 1.0);
  if (kind == RandomKind::kRandomRhs) {
    for (int i = 0; i < m; ++i) lp.b_eq(i) = Uniform(rng, -1.0, 1.0);
  } else {
    VectorXd x0(n);
    for (int j = 0; j < n; ++j) {
      if (integer) {
        x0(j) = UniformInt(rng, 0, 2);
      } else {
        x0(j) = Unit(rng) < 1.0 / 3.0 ? 0.0 : Uniform(rng, 0.0, 2.0);
      }
    }
    lp.b_eq = lp.A_eq * x0;
  }
  for (int j = 0; j < n; ++j) {
    switch (kind) {
      case RandomKind::kFeasibleInteger:
        lp.cost(j) = UniformInt(rng, -2, 2);
        break;
      case RandomKind::kFeasiblePositiveCost:
        lp.cost(j) = Uniform(rng, 0.0, 1.0);
        break;
      default:
        lp.cost(j) = Uniform(rng, -1.0, 1.0);
        break;
    }
  }
  return lp;
}

// ----- Catalogue, both backends ---------------------------------------------------------------

class LpCatalogueTest : public ::testing::TestWithParam<std::tuple<LpBackend, int>> {};

// Each catalogue case, on each backend, gives the hand-computed status, objective, x and basis.
TEST_P(LpCatalogueTest, MatchesHandAnswer) {
  const auto [backend, index] = GetParam();
  const LpCase& c = Catalogue()[index];
  const LpResult r = SolveLp(c.lp, backend);
  EXPECT_EQ(r.backend, backend);
  ExpectMatchesCase(c, r);
}

INSTANTIATE_TEST_SUITE_P(Lp, LpCatalogueTest,
                         ::testing::Combine(::testing::ValuesIn(kBackends),
                                            ::testing::Range(0,
                                                             static_cast<int>(Catalogue().size()))),
                         [](const ::testing::TestParamInfo<LpCatalogueTest::ParamType>& info) {
                           return std::string(ToString(std::get<0>(info.param))) + "_" +
                                  Catalogue()[std::get<1>(info.param)].name;
                         });

// Catalogue names are unique (the parameterised test names depend on it).
TEST(LpCatalogueNamesTest, Unique) {
  std::vector<std::string> names;
  for (const LpCase& c : Catalogue()) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  EXPECT_TRUE(std::adjacent_find(names.begin(), names.end()) == names.end());
}

// Clp and enumeration agree on status and objective over the whole catalogue.
TEST(LpBackendAgreementTest, Catalogue) {
  for (const LpCase& c : Catalogue()) {
    SCOPED_TRACE(c.name);
    ExpectBackendsAgree(SolveLp(c.lp, LpBackend::kClp), SolveLp(c.lp, LpBackend::kEnumeration));
  }
}

// Clp and enumeration agree on 2,000 seeded random 3-row LPs, and every optimum is valid.
TEST(LpBackendAgreementTest, TwoThousandSeededRandomLps) {
  constexpr std::uint64_t kSeed = 20240611;
  constexpr int kCount = 2000;
  std::mt19937_64 rng(kSeed);
  int optimal = 0, infeasible = 0, unbounded = 0;
  for (int k = 0; k < kCount; ++k) {
    const auto kind = static_cast<RandomKind>(k % kRandomKinds);
    const LinearProgram lp = RandomLp(rng, kind);
    SCOPED_TRACE("random LP " + std::to_string(k) + " (seed " + std::to_string(kSeed) + ")");
    const LpResult clp = SolveLp(lp, LpBackend::kClp);
    const LpResult enumeration = SolveLp(lp, LpBackend::kEnumeration);
    ExpectBackendsAgree(clp, enumeration);
    if (clp.status == LpStatus::kOptimal) ExpectValidOptimum(lp, clp);
    if (enumeration.status == LpStatus::kOptimal) ExpectValidOptimum(lp, enumeration);
    switch (enumeration.status) {
      case LpStatus::kOptimal:
        ++optimal;
        break;
      case LpStatus::kInfeasible:
        ++infeasible;
        break;
      case LpStatus::kUnbounded:
        ++unbounded;
        break;
      case LpStatus::kFailed:
        ADD_FAILURE() << enumeration.message;
        break;
    }
    if (::testing::Test::HasFailure()) break;  // one diagnosed LP beats 2,000 repeats
  }
  // Each status occurs often enough for the comparison to mean something.
  EXPECT_GE(optimal, 400);
  EXPECT_GE(infeasible, 200);
  EXPECT_GE(unbounded, 200);
  RecordProperty("optimal", optimal);
  RecordProperty("infeasible", infeasible);
  RecordProperty("unbounded", unbounded);
}

// The enumeration skips its search for an improving ray where the data rule one out: a
// non-negative cost (feasibility and residual LPs) or a row of one sign (sum x = 1). On 600
// seeded random LPs of those shapes — some with negative costs that only the bounding row keeps
// finite — it agrees with Clp, never says unbounded, and each answer is a valid optimum; the
// same LPs with the bounding row removed are unbounded where Clp says so.
TEST(LpBackendAgreementTest, BoundedShapesNeverUnbounded) {
  constexpr std::uint64_t kSeed = 20261221;
  std::mt19937_64 rng(kSeed);
  auto u = [&](std::mt19937_64& r) { return Uniform(r, -1.0, 1.0); };
  int optimal = 0, unbounded_without_row = 0;
  for (int k = 0; k < 600; ++k) {
    const int m = 2 + k % 3;  // rows besides the bounding one
    const int n = 4 + k % 5;  // columns
    const bool bounding_row = k % 2 == 0;
    LinearProgram lp;
    lp.A_eq = MatrixXd(m + (bounding_row ? 1 : 0), n);
    lp.b_eq = VectorXd(lp.A_eq.rows());
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) lp.A_eq(i, j) = u(rng);
      lp.b_eq(i) = 0.1 * u(rng);
    }
    lp.cost = VectorXd(n);
    for (int j = 0; j < n; ++j) lp.cost(j) = bounding_row ? u(rng) : std::abs(u(rng));
    if (bounding_row) {
      for (int j = 0; j < n; ++j) lp.A_eq(m, j) = 0.5 + 0.5 * std::abs(u(rng));
      lp.b_eq(m) = 1.0;
    }
    SCOPED_TRACE("bounded-shape LP " + std::to_string(k) + " (seed " + std::to_string(kSeed) + ")");
    const LpResult clp = SolveLp(lp, LpBackend::kClp);
    const LpResult enumeration = SolveLp(lp, LpBackend::kEnumeration);
    ExpectBackendsAgree(clp, enumeration);
    EXPECT_NE(enumeration.status, LpStatus::kUnbounded);
    if (enumeration.status == LpStatus::kOptimal) {
      ExpectValidOptimum(lp, enumeration);
      ++optimal;
    }
    if (bounding_row) {
      // Without the bounding row the ray search runs: it must find Clp's rays.
      LinearProgram open = lp;
      open.A_eq = lp.A_eq.topRows(m);
      open.b_eq = lp.b_eq.head(m);
      const LpResult open_clp = SolveLp(open, LpBackend::kClp);
      ExpectBackendsAgree(open_clp, SolveLp(open, LpBackend::kEnumeration));
      unbounded_without_row += open_clp.status == LpStatus::kUnbounded;
    }
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GE(optimal, 150);
  EXPECT_GE(unbounded_without_row, 50);
}

// kAuto answers three-row LPs of up to kAutoEnumerationColumnsThreeRows columns (the grasp
// classifier's residual LP with five to ten contacts) by enumeration, with Clp's answer.
TEST(LpBackendAgreementTest, AutoEnumeratesWideThreeRowLps) {
  std::mt19937_64 rng(7);
  auto u = [&](std::mt19937_64& r) { return Uniform(r, -1.0, 1.0); };
  for (int n : {11, 16, 17}) {
    LinearProgram lp;
    lp.A_eq = MatrixXd(3, n);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < n; ++j) lp.A_eq(i, j) = u(rng);
    lp.b_eq = VectorXd(3);
    for (int i = 0; i < 3; ++i) lp.b_eq(i) = u(rng);
    lp.cost = VectorXd(n);
    for (int j = 0; j < n; ++j) lp.cost(j) = std::abs(u(rng));
    const LpResult automatic = SolveLp(lp, LpBackend::kAuto);
    EXPECT_EQ(automatic.backend,
              n <= kAutoEnumerationColumnsThreeRows ? LpBackend::kEnumeration : LpBackend::kClp)
        << n;
    ExpectBackendsAgree(SolveLp(lp, LpBackend::kClp), automatic);
  }
}

// ----- Properties -----------------------------------------------------------------------------

class LpBackendTest : public ::testing::TestWithParam<LpBackend> {};

// The same input gives the same output bits, call after call.
TEST_P(LpBackendTest, Deterministic) {
  std::mt19937_64 rng(7);
  for (const LpCase& c : Catalogue()) {
    SCOPED_TRACE(c.name);
    EXPECT_TRUE(SameResult(SolveLp(c.lp, GetParam()), SolveLp(c.lp, GetParam())));
  }
  for (int k = 0; k < 200; ++k) {
    const LinearProgram lp = RandomLp(rng, static_cast<RandomKind>(k % kRandomKinds));
    EXPECT_TRUE(SameResult(SolveLp(lp, GetParam()), SolveLp(lp, GetParam()))) << "random " << k;
  }
}

// Solving from four threads at once gives bit for bit the serial answers (no shared state).
TEST_P(LpBackendTest, ThreadSafe) {
  const LpBackend backend = GetParam();
  std::vector<LpResult> serial;
  for (const LpCase& c : Catalogue()) serial.push_back(SolveLp(c.lp, backend));
  constexpr int kThreads = 4;
  constexpr int kRepeats = 20;
  std::array<int, kThreads> mismatches{};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < kRepeats; ++rep)
        for (size_t k = 0; k < Catalogue().size(); ++k)
          if (!SameResult(SolveLp(Catalogue()[k].lp, backend), serial[k])) ++mismatches[t];
    });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

// Nothing reaches stdout or stderr, whatever the outcome.
TEST_P(LpBackendTest, Silent) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  std::mt19937_64 rng(11);
  for (const LpCase& c : Catalogue()) (void)SolveLp(c.lp, GetParam());
  for (int k = 0; k < 100; ++k)
    (void)SolveLp(RandomLp(rng, static_cast<RandomKind>(k % kRandomKinds)), GetParam());
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

// Scaling rows and cost by powers of two scales the objective and changes nothing else, bitwise.
TEST_P(LpBackendTest, PowerOfTwoScalingIsExact) {
  std::mt19937_64 rng(13);
  for (int k = 0; k < 200; ++k) {
    const LinearProgram lp = RandomLp(rng, static_cast<RandomKind>(k % kRandomKinds));
    LinearProgram scaled = lp;
    for (Eigen::Index i = 0; i < lp.A_eq.rows(); ++i) {
      const double f = std::ldexp(1.0, UniformInt(rng, -40, 40));
      scaled.A_eq.row(i) *= f;
      scaled.b_eq(i) *= f;
    }
    const double g = std::ldexp(1.0, UniformInt(rng, -40, 40));
    scaled.cost *= g;
    const LpResult a = SolveLp(lp, GetParam());
    const LpResult b = SolveLp(scaled, GetParam());
    ASSERT_EQ(a.status, b.status) << "random " << k;
    EXPECT_TRUE(SameBits(g * a.objective, b.objective)) << "random " << k;
    EXPECT_EQ(a.basis, b.basis) << "random " << k;
    ASSERT_EQ(a.x.size(), b.x.size());
    for (Eigen::Index j = 0; j < a.x.size(); ++j) EXPECT_TRUE(SameBits(a.x(j), b.x(j)));
  }
}

// A violation within feasibility_tol counts as feasible (reported x = 0); 1e-6 is infeasible.
TEST_P(LpBackendTest, FeasibilityTolerance) {
  const LpResult within = SolveLp({Vec({1.0}), Mat({{1.0}}), Vec({-1e-12})}, GetParam());
  ASSERT_EQ(within.status, LpStatus::kOptimal) << within.message;
  EXPECT_EQ(within.x(0), 0.0);
  EXPECT_EQ(within.objective, 0.0);
  const LpResult beyond = SolveLp({Vec({1.0}), Mat({{1.0}}), Vec({-1e-6})}, GetParam());
  EXPECT_EQ(beyond.status, LpStatus::kInfeasible);
}

// The tolerance is relative to the row's scale: 1e8 x = -1e-4 is within it, so x = 0.
TEST_P(LpBackendTest, ToleranceIsRelativeToRowScale) {
  const LpResult r = SolveLp({Vec({1.0}), Mat({{1e8}}), Vec({-1e-4})}, GetParam());
  ASSERT_EQ(r.status, LpStatus::kOptimal) << r.message;
  EXPECT_EQ(r.x(0), 0.0);
}

// Enumeration refuses more than max_enumeration_columns columns (kFailed); Clp solves the LP.
TEST_P(LpBackendTest, EnumerationColumnLimit) {
  // The palm block with its right contact copied 16 times: c_left = 0.5 and the copies share
  // 0.5; cost 1 each: objective 1.
  constexpr int kColumns = 17;
  MatrixXd W(3, kColumns);
  W.col(0) << 0.0, 1.0, -1.0;
  for (int j = 1; j < kColumns; ++j) W.col(j) << 0.0, 1.0, 1.0;
  const LinearProgram lp{VectorXd::Ones(kColumns), W, Vec({0.0, 1.0, 0.0})};
  const LpResult r = SolveLp(lp, GetParam());
  if (GetParam() == LpBackend::kEnumeration) {
    EXPECT_EQ(r.status, LpStatus::kFailed);
    EXPECT_TRUE(std::regex_search(r.message, std::regex("limited to 16 columns.*has 17")))
        << r.message;
    EXPECT_EQ(r.x.size(), 0);
  } else {
    ASSERT_EQ(r.status, LpStatus::kOptimal) << r.message;
    EXPECT_NEAR(r.objective, 1.0, kTol);
  }
  LpOptions small;
  small.max_enumeration_columns = 2;
  const LpResult one = SolveLp({Vec({2.0}), Mat({{3.0}}), Vec({6.0})}, GetParam(), small);
  EXPECT_EQ(one.status, LpStatus::kOptimal);
  const LpResult three =
      SolveLp({Vec({1.0, 1.0, 1.0}), Mat({{1.0, 1.0, 1.0}}), Vec({1.0})}, GetParam(), small);
  EXPECT_EQ(three.status,
            GetParam() == LpBackend::kEnumeration ? LpStatus::kFailed : LpStatus::kOptimal);
}

// Malformed problems are bugs: REGRASP_DEMAND throws InternalError naming what is wrong.
TEST_P(LpBackendTest, ValidatesSizesAndValues) {
  const LinearProgram good{Vec({1.0, 1.0}), Mat({{1.0, 1.0}}), Vec({1.0})};
  auto expect_throw = [&](LinearProgram lp, const std::string& pattern, LpOptions options = {}) {
    try {
      (void)SolveLp(lp, GetParam(), options);
      ADD_FAILURE() << "no throw; expected " << pattern;
    } catch (const base::InternalError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern))) << e.what();
    }
  };
  LinearProgram lp = good;
  lp.cost = Vec({1.0, 1.0, 1.0});
  expect_throw(lp, "A_eq has 2 columns but cost has 3 entries");
  lp = good;
  lp.b_eq = Vec({1.0, 2.0});
  expect_throw(lp, "A_eq has 1 rows but b_eq has 2 entries");
  expect_throw({VectorXd(0), MatrixXd(1, 0), Vec({1.0})}, "at least one column");
  expect_throw({Vec({1.0}), MatrixXd(0, 1), VectorXd(0)}, "at least one row");
  lp = good;
  lp.A_eq(0, 1) = std::nan("");
  expect_throw(lp, "A_eq has a non-finite entry");
  lp = good;
  lp.b_eq(0) = INFINITY;
  expect_throw(lp, "b_eq has a non-finite entry");
  lp = good;
  lp.cost(0) = -INFINITY;
  expect_throw(lp, "cost has a non-finite entry");
  LpOptions bad;
  bad.feasibility_tol = 0.0;
  expect_throw(good, "feasibility_tol", bad);
  bad = {};
  bad.optimality_tol = std::nan("");
  expect_throw(good, "optimality_tol", bad);
  bad = {};
  bad.max_enumeration_columns = -1;
  expect_throw(good, "max_enumeration_columns", bad);
}

INSTANTIATE_TEST_SUITE_P(Lp, LpBackendTest, ::testing::ValuesIn(kBackends),
                         [](const ::testing::TestParamInfo<LpBackend>& info) {
                           return std::string(ToString(info.param));
                         });

// Enumeration breaks ties (degenerate vertex, duplicates, 1e-10 near-tie) by smallest basis.
TEST(LpEnumerationTest, BreaksTiesByLexicographicallySmallestBasis) {
  const std::vector<std::pair<std::string, std::vector<int>>> expected = {
      {"DuplicateColumnsTie", {0, 1}},                // {0, 1} and {0, 2}: cost 1
      {"ConcurrentNormalsDegenerateVertex", {0, 1}},  // {0, 1} and {0, 2}: x = (1, 0, 0)
      {"NearlyParallelColumnsTie", {0, 1}},           // {0, 1} and {0, 2}: cost -1
      {"BlockOnPalmSqueezedMinForce", {0, 1, 2}},     // {0, 1, 2} and {0, 1, 3}: x = (.5, .5, 0, 0)
  };
  for (const auto& [name, basis] : expected) {
    SCOPED_TRACE(name);
    const auto it = std::find_if(Catalogue().begin(), Catalogue().end(),
                                 [&](const LpCase& c) { return c.name == name; });
    ASSERT_NE(it, Catalogue().end());
    const LpResult r = SolveLp(it->lp, LpBackend::kEnumeration);
    ASSERT_EQ(r.status, LpStatus::kOptimal);
    EXPECT_EQ(r.basis, basis);
  }
}

// Statuses and backends have stable names (they appear in reports).
TEST(LpToStringTest, Names) {
  EXPECT_EQ(ToString(LpStatus::kOptimal), "optimal");
  EXPECT_EQ(ToString(LpStatus::kInfeasible), "infeasible");
  EXPECT_EQ(ToString(LpStatus::kUnbounded), "unbounded");
  EXPECT_EQ(ToString(LpStatus::kFailed), "failed");
  EXPECT_EQ(ToString(LpBackend::kClp), "clp");
  EXPECT_EQ(ToString(LpBackend::kEnumeration), "enumeration");
}

}  // namespace
}  // namespace regrasp::mechanics
