#include "regrasp/base/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace regrasp::base {
namespace {

// The first outputs for seed 0 equal the reference xoshiro256** seeded by splitmix64, computed by
// hand-transcribing the published algorithms into this test (independent of random.cc's code).
TEST(RngTest, MatchesReferenceAlgorithm) {
  auto splitmix = [](std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  std::uint64_t x = 12345, s[4];
  for (auto& w : s) w = splitmix(x);
  auto rotl = [](std::uint64_t v, int k) { return (v << k) | (v >> (64 - k)); };
  Rng rng(12345);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t expect = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    ASSERT_EQ(rng.NextU64(), expect) << "output " << i;
  }
}

// Same seed, same stream; different seeds, different streams; copies continue identically.
TEST(RngTest, DeterministicBySeed) {
  Rng a(7), b(7), c(8);
  for (int i = 0; i < 10; ++i) {
    const auto va = a.NextU64();
    EXPECT_EQ(va, b.NextU64());
    EXPECT_NE(va, c.NextU64());
  }
  Rng copy = a;
  EXPECT_EQ(copy.Uniform01(), a.Uniform01());
  EXPECT_EQ(a.seed(), 7u);
}

// Uniform01 lies in [0, 1) with mean 1/2 and variance 1/12 (200,000 draws: 5-sigma tolerances).
TEST(RngTest, UniformMoments) {
  Rng rng(1);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  // The sample variance's variance is (mu4 - sigma^4) / n = 1 / (180 n) for U(0, 1).
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
  for (int i = 0; i < 1000; ++i) {
    const double v = rng.Uniform(-3.0, 2.0);
    ASSERT_GE(v, -3.0);
    ASSERT_LT(v, 2.0);
  }
  EXPECT_EQ(rng.Uniform(4.0, 4.0), 4.0);
}

// UniformInt(n) hits every value of [0, n) about equally often (chi-square, 6 bins, 60,000 draws;
// 99.99% critical value of chi2 with 5 d.o.f. is 25.7) and never leaves the range.
TEST(RngTest, UniformIntIsUnbiased) {
  Rng rng(3);
  std::vector<int> count(6, 0);
  const int n = 60000;
  for (int i = 0; i < n; ++i) {
    const auto k = rng.UniformInt(6);
    ASSERT_LT(k, 6u);
    ++count[k];
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / 6.0) * (c - n / 6.0) / (n / 6.0);
  EXPECT_LT(chi2, 25.7);
  EXPECT_EQ(rng.UniformInt(1), 0u);
}

// Normal() has mean 0, variance 1 and about 68.27% of draws within one sigma (200,000 draws).
TEST(RngTest, NormalMoments) {
  Rng rng(5);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  int within = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    within += std::abs(z) < 1.0;
  }
  EXPECT_NEAR(sum / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(static_cast<double>(within) / n, 0.682689, 5 * std::sqrt(0.2166 / n));
}

// Fork(k) does not advance the parent, is reproducible, and different k give different streams.
TEST(RngTest, ForkIsIndependentOfParentState) {
  Rng a(11);
  const Rng f1 = a.Fork(0);
  a.NextU64();
  Rng f1_again = a.Fork(0);
  Rng f1_copy = f1;
  EXPECT_EQ(f1_copy.NextU64(), f1_again.NextU64());
  Rng f2 = a.Fork(1);
  Rng f1_b = a.Fork(0);
  EXPECT_NE(f1_b.NextU64(), f2.NextU64());
  EXPECT_NE(a.Fork(0).seed(), Rng(12).Fork(0).seed());
}

}  // namespace
}  // namespace regrasp::base
