// The statistics of the reaching study (reach.md, "What a good reimplementation adds"): a mean
// with its Student-t confidence interval, and the Mann-Whitney U rank test that compares the final
// fitness of two variants over independent runs (seeds). Both are small, exact where cheap, and
// depend on nothing but the standard library, so `regrasp evolve-study` and its tests agree with
// any statistics package to the stated tolerances.
//
// Inputs are plain samples (no units: the numbers are fitness values in [0, 1]). Every function
// throws InputError for a sample it cannot use (too few values, a non-finite value, a confidence
// outside (0, 1)): study results come from files a user can edit.
#pragma once

#include <span>

namespace regrasp::reach {

struct MeanInterval {
  double mean = 0;
  /// The interval [lo, hi] = mean -+ t_{(1+confidence)/2, n-1} * s / sqrt(n), s the sample
  /// (n - 1) standard deviation. Equal to the mean when every value is the same.
  double lo = 0, hi = 0;
  int n = 0;
};

/// Mean with a two-sided Student-t confidence interval (confidence e.g. 0.95). Needs n >= 2
/// finite values and 0 < confidence < 1; otherwise InputError.
MeanInterval MeanConfidenceInterval(std::span<const double> x, double confidence = 0.95);

/// The median of x (the mean of the two middle values for an even count). Throws InputError for
/// an empty sample or a non-finite value.
double Median(std::span<const double> x);

/// The p-quantile of Student's t distribution with `dof` (>= 1) degrees of freedom, 0 < p < 1:
/// the t with P(T <= t) = p. The CDF is the closed form for integer degrees of freedom
/// (Abramowitz & Stegun 26.7.3-4, a finite sum of powers of cos(atan(t / sqrt(dof)))), inverted by
/// bisection to the last bit. The CDF's absolute error is below 1e-12 (a sum of at most dof / 2
/// positive terms); quantiles of p within 1e-9 of 0 or 1 lose digits to that. InputError outside
/// the domain (dof in [1, 100000], p in (0, 1)).
double StudentTQuantile(double p, int dof);

/// The CDF P(T <= t) of Student's t distribution with `dof` degrees of freedom (as above).
double StudentTCdf(double t, int dof);

/// How MannWhitneyU computes its p-value.
enum class RankMethod {
  /// Exact when n1 + n2 <= kExactRankLimit, normal approximation otherwise.
  kAuto,
  /// The exact permutation distribution of U (ties included: see MannWhitneyU).
  kExact,
  /// The normal approximation with tie and continuity correction.
  kNormal,
};

/// Largest n1 + n2 for which kAuto uses the exact distribution (the count table has
/// n1 * (n1 + n2)^2 / 2 entries at most: a few million here).
inline constexpr int kExactRankLimit = 60;

struct RankTest {
  /// U of x: the number of pairs (x_i, y_j) with x_i > y_j, ties counting 1/2
  /// (= R_x - n1 (n1 + 1) / 2 with mid-ranks). U of y is n1 n2 - u.
  double u = 0;
  /// (u - n1 n2 / 2 -+ 1/2) / sigma_U with the tie-corrected sigma_U (the continuity correction
  /// moves u half a step toward the mean, and never past it); 0 when sigma_U = 0 (all values
  /// equal). Reported for both methods.
  double z = 0;
  /// Two-sided p: exact: min(1, 2 min(P(U <= u), P(U >= u))) under the permutation distribution;
  /// normal: 2 (1 - Phi(|z|)).
  double p_two_sided = 1;
  int n1 = 0, n2 = 0;
  /// True when p came from the exact distribution.
  bool exact = false;
};

/// Mann-Whitney U (Wilcoxon rank-sum) test of x vs y (two independent samples, each n >= 1,
/// finite values; otherwise InputError). Ties get mid-ranks. The exact p is the permutation
/// distribution of the rank sum given the observed ties (every split of the n1 + n2 mid-ranks into
/// groups of n1 and n2 equally likely), counted by dynamic programming; without ties it is the
/// classical Mann-Whitney table. The normal approximation uses
///   sigma_U^2 = n1 n2 / 12 ((N + 1) - sum(t^3 - t) / (N (N - 1))), N = n1 + n2,
/// t the size of each group of tied values, and the continuity correction of 1/2.
RankTest MannWhitneyU(std::span<const double> x, std::span<const double> y,
                      RankMethod method = RankMethod::kAuto);

}  // namespace regrasp::reach
