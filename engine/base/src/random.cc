#include "regrasp/base/random.h"

#include <cmath>
#include <numbers>

#include "regrasp/base/check.h"

namespace regrasp::base {
namespace {

std::uint64_t SplitMix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

constexpr std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

Rng::Rng(std::uint64_t seed) : seed_(seed) {
  std::uint64_t x = seed;
  for (auto& word : s_) word = SplitMix64(x);  // never all zero: splitmix64 is a bijection of x
}

std::uint64_t Rng::NextU64() {
  const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double lo, double hi) {
  REGRASP_DEMAND(std::isfinite(lo) && std::isfinite(hi) && lo <= hi);
  const double v = lo + (hi - lo) * Uniform01();
  return v < hi ? v : lo;  // (hi - lo) * u can round up to hi - lo
}

std::uint64_t Rng::UniformInt(std::uint64_t n) {
  REGRASP_DEMAND(n >= 1);
  // Lemire (2019): the high word of x * n is uniform once the biased low words are rejected.
  unsigned __int128 m = static_cast<unsigned __int128>(NextU64()) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<unsigned __int128>(NextU64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

double Rng::Normal() {
  const double u1 = 1.0 - Uniform01();  // (0, 1]: log is finite
  const double u2 = Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Rng Rng::Fork(std::uint64_t stream) const {
  // Mix the parent's seed and the stream index through two splitmix64 rounds so that nearby
  // (seed, stream) pairs give unrelated seeds.
  std::uint64_t x = seed_ ^ 0xD1B54A32D192ED03ULL;
  const std::uint64_t a = SplitMix64(x);
  std::uint64_t y = a ^ (stream * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL);
  return Rng(SplitMix64(y));
}

}  // namespace regrasp::base
