#include "regrasp/reach/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include "regrasp/base/check.h"
#include "regrasp/geometry/pose2.h"

namespace regrasp::reach {
namespace {

constexpr int kMaxDof = 100000;

void RequireFinite(std::span<const double> x, const char* what) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw base::InputError(std::string(what) + ": value " + std::to_string(i) + " is not finite");
    }
  }
}

void RequireDof(int dof) {
  if (dof < 1 || dof > kMaxDof) {
    throw base::InputError("Student t: degrees of freedom must be in [1, " +
                           std::to_string(kMaxDof) + "], got " + std::to_string(dof));
  }
}

// P(|T| < |t|) for integer dof, Abramowitz & Stegun 26.7.3 (odd) and 26.7.4 (even). A finite
// sum, so no special functions (and no lgamma with its global sign variable) are involved.
double AbsBelow(double t, int dof) {
  const double theta = std::atan(std::fabs(t) / std::sqrt(static_cast<double>(dof)));
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double c2 = c * c;
  if (dof % 2 == 1) {
    if (dof == 1) return 2.0 * theta / geometry::kPi;
    // cos + (2/3) cos^3 + (2 4)/(3 5) cos^5 + ... up to cos^(dof-2).
    double term = c;
    double sum = c;
    for (int k = 1; 2 * k + 1 <= dof - 2; ++k) {
      term *= c2 * (2.0 * k) / (2.0 * k + 1.0);
      sum += term;
    }
    return std::min(1.0, 2.0 / geometry::kPi * (theta + s * sum));
  }
  // 1 + (1/2) cos^2 + (1 3)/(2 4) cos^4 + ... up to cos^(dof-2).
  double term = 1.0;
  double sum = 1.0;
  for (int k = 1; 2 * k <= dof - 2; ++k) {
    term *= c2 * (2.0 * k - 1.0) / (2.0 * k);
    sum += term;
  }
  return std::min(1.0, s * sum);
}

double NormalUpperTail(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

}  // namespace

double StudentTCdf(double t, int dof) {
  RequireDof(dof);
  if (std::isnan(t)) throw base::InputError("Student t: the argument is not a number");
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double half = 0.5 * AbsBelow(t, dof);
  return t >= 0 ? 0.5 + half : 0.5 - half;
}

double StudentTQuantile(double p, int dof) {
  RequireDof(dof);
  if (!(p > 0.0 && p < 1.0)) {
    throw base::InputError("Student t quantile: p must be in (0, 1), got " + std::to_string(p));
  }
  if (p == 0.5) return 0.0;
  // Solve for |t| against the upper half (symmetry), then put the sign back.
  const double q = p > 0.5 ? p : 1.0 - p;
  double lo = 0.0;
  double hi = 1.0;
  while (StudentTCdf(hi, dof) < q && hi < 1e300) hi *= 2.0;
  // Bisection until the bracket cannot shrink: the CDF is monotone, so this ends at the
  // representable t closest to the root (about 1100 halvings at most, usually ~60).
  for (int i = 0; i < 2000; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (StudentTCdf(mid, dof) < q) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double t = 0.5 * (lo + hi);
  return p > 0.5 ? t : -t;
}

MeanInterval MeanConfidenceInterval(std::span<const double> x, double confidence) {
  if (x.size() < 2) {
    throw base::InputError("confidence interval: needs at least 2 values, got " +
                           std::to_string(x.size()));
  }
  if (x.size() > static_cast<std::size_t>(kMaxDof)) {
    throw base::InputError("confidence interval: at most " + std::to_string(kMaxDof) +
                           " values, got " + std::to_string(x.size()));
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw base::InputError("confidence interval: confidence must be in (0, 1), got " +
                           std::to_string(confidence));
  }
  RequireFinite(x, "confidence interval");
  const double n = static_cast<double>(x.size());
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  // Two passes: the sum of squared deviations, not E[x^2] - E[x]^2 (cancellation).
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / (n - 1.0));
  const int dof = static_cast<int>(x.size()) - 1;
  const double half = StudentTQuantile(0.5 + 0.5 * confidence, dof) * sd / std::sqrt(n);
  return {mean, mean - half, mean + half, static_cast<int>(x.size())};
}

double Median(std::span<const double> x) {
  if (x.empty()) throw base::InputError("median: the sample is empty");
  RequireFinite(x, "median");
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  const std::size_t n = s.size();
  return n % 2 == 1 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

namespace {

// The pooled sample's doubled mid-ranks: each value gets twice its mid-rank, so a tie group
// over ranks a..b (1-based) gets a + b, an integer, and rank sums stay exact for the counting
// in ExactTwoSidedP. doubled_rank is in sorted order; the sum is over x's values; tie_term is
// sum(t^3 - t) over tie groups.
struct DoubledRanks {
  std::vector<std::int64_t> doubled_rank;
  std::int64_t doubled_rank_sum_x = 0;
  double tie_term = 0.0;
};

DoubledRanks RankPooled(std::span<const double> x, std::span<const double> y) {
  const int n = static_cast<int>(x.size() + y.size());
  struct Item {
    double value;
    bool in_x;
  };
  std::vector<Item> pooled;
  pooled.reserve(static_cast<std::size_t>(n));
  for (double v : x) pooled.push_back({v, true});
  for (double v : y) pooled.push_back({v, false});
  std::stable_sort(pooled.begin(), pooled.end(),
                   [](const Item& a, const Item& b) { return a.value < b.value; });
  DoubledRanks out;
  out.doubled_rank.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n;) {
    int j = i;
    while (j + 1 < n && pooled[static_cast<std::size_t>(j + 1)].value ==
                            pooled[static_cast<std::size_t>(i)].value) {
      ++j;
    }
    const std::int64_t r2 = static_cast<std::int64_t>(i + 1) + static_cast<std::int64_t>(j + 1);
    for (int k = i; k <= j; ++k) {
      out.doubled_rank[static_cast<std::size_t>(k)] = r2;
      if (pooled[static_cast<std::size_t>(k)].in_x) out.doubled_rank_sum_x += r2;
    }
    const double t = static_cast<double>(j - i + 1);
    out.tie_term += t * t * t - t;
    i = j + 1;
  }
  return out;
}

// The exact two-sided p-value of x's doubled rank sum among all n1-subsets of the pooled ranks.
// count[k][s]: the number of k-element subsets of the pooled items seen so far whose doubled
// ranks sum to s. Every n1-subset is one equally likely labelling under the null hypothesis.
// Counts are doubles: C(120, 60) ~ 1e35 is far inside their range, and the ratios below need
// no more than double precision.
double ExactTwoSidedP(const DoubledRanks& ranks, int n1) {
  const int n = static_cast<int>(ranks.doubled_rank.size());
  const std::int64_t max_sum = static_cast<std::int64_t>(n) * (n + 1);
  const std::size_t width = static_cast<std::size_t>(max_sum + 1);
  std::vector<double> count(static_cast<std::size_t>(n1 + 1) * width, 0.0);
  count[0] = 1.0;
  for (int i = 0; i < n; ++i) {
    const std::int64_t r2 = ranks.doubled_rank[static_cast<std::size_t>(i)];
    for (int k = std::min(i + 1, n1); k >= 1; --k) {
      double* row = &count[static_cast<std::size_t>(k) * width];
      const double* below = &count[static_cast<std::size_t>(k - 1) * width];
      for (std::int64_t s = max_sum; s >= r2; --s) row[s] += below[s - r2];
    }
  }
  const double* row = &count[static_cast<std::size_t>(n1) * width];
  double total = 0.0;
  double at_most = 0.0;
  double at_least = 0.0;
  for (std::int64_t s = 0; s <= max_sum; ++s) {
    total += row[s];
    if (s <= ranks.doubled_rank_sum_x) at_most += row[s];
    if (s >= ranks.doubled_rank_sum_x) at_least += row[s];
  }
  REGRASP_DEMAND(total > 0.0);
  return std::min(1.0, 2.0 * std::min(at_most, at_least) / total);
}

}  // namespace

RankTest MannWhitneyU(std::span<const double> x, std::span<const double> y, RankMethod method) {
  if (x.empty() || y.empty()) {
    throw base::InputError("Mann-Whitney U: both samples need at least one value, got " +
                           std::to_string(x.size()) + " and " + std::to_string(y.size()));
  }
  if (x.size() + y.size() > static_cast<std::size_t>(kMaxDof)) {
    throw base::InputError("Mann-Whitney U: at most " + std::to_string(kMaxDof) + " values in all");
  }
  RequireFinite(x, "Mann-Whitney U: first sample");
  RequireFinite(y, "Mann-Whitney U: second sample");
  const int n1 = static_cast<int>(x.size());
  const int n2 = static_cast<int>(y.size());
  const int n = n1 + n2;
  if (method == RankMethod::kExact && n > 2 * kExactRankLimit) {
    throw base::InputError("Mann-Whitney U: the exact test is limited to n1 + n2 <= " +
                           std::to_string(2 * kExactRankLimit) + ", got " + std::to_string(n));
  }

  const DoubledRanks ranks = RankPooled(x, y);
  const double tie_term = ranks.tie_term;
  const std::int64_t doubled_min_sum = static_cast<std::int64_t>(n1) * (n1 + 1);
  RankTest result;
  result.n1 = n1;
  result.n2 = n2;
  result.u = 0.5 * static_cast<double>(ranks.doubled_rank_sum_x - doubled_min_sum);

  const double nn = static_cast<double>(n);
  const double mean_u = 0.5 * n1 * static_cast<double>(n2);
  const double var_u = static_cast<double>(n1) * n2 / 12.0 *
                       ((nn + 1.0) - (n > 1 ? tie_term / (nn * (nn - 1.0)) : 0.0));
  const double sigma_u = var_u > 0.0 ? std::sqrt(var_u) : 0.0;
  const double d = result.u - mean_u;
  const double corrected = std::max(0.0, std::fabs(d) - 0.5);
  result.z = sigma_u > 0.0 ? std::copysign(corrected / sigma_u, d) : 0.0;

  const bool exact =
      method == RankMethod::kExact || (method == RankMethod::kAuto && n <= kExactRankLimit);
  if (!exact) {
    result.p_two_sided =
        sigma_u > 0.0 ? std::min(1.0, 2.0 * NormalUpperTail(std::fabs(result.z))) : 1.0;
    return result;
  }
  result.p_two_sided = ExactTwoSidedP(ranks, n1);
  result.exact = true;
  return result;
}

}  // namespace regrasp::reach
