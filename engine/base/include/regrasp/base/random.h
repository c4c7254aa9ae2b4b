// Rng: the one seeded random-number generator of regrasp (scene generator, reaching experiment).
//
// xoshiro256** (Blackman & Vigna) seeded through splitmix64, with its own distributions, so a seed
// gives the same numbers on every platform and standard library (std::uniform_real_distribution
// and std::normal_distribution are implementation-defined). There is no global generator: the
// caller owns every Rng and records its seed. An Rng is a small value; copying it copies the
// stream.
//
// Substreams: Fork(k) derives an independent generator from this one's seed and the integer k,
// without advancing this one. Work split over threads takes Fork(item index), so results do not
// depend on how many threads run or in which order.
#pragma once

#include <array>
#include <cstdint>

namespace regrasp::base {

class Rng {
 public:
  /// A generator whose whole stream is fixed by `seed` (any value, 0 included).
  explicit Rng(std::uint64_t seed);

  /// The seed this generator was constructed (or forked) from.
  [[nodiscard]] std::uint64_t seed() const { return seed_; }

  /// The next 64 random bits.
  std::uint64_t NextU64();
  /// Uniform in [0, 1): 53 random bits, so every value is a multiple of 2^-53.
  double Uniform01();
  /// Uniform in [lo, hi). Precondition (checked): lo <= hi, both finite.
  double Uniform(double lo, double hi);
  /// Uniform integer in [0, n), unbiased (Lemire's multiply-and-reject). Precondition: n >= 1.
  std::uint64_t UniformInt(std::uint64_t n);
  /// Standard normal N(0, 1) by the Box-Muller transform (two uniforms per call, none cached).
  double Normal();

  /// An independent generator for substream `stream`; this generator is not advanced.
  [[nodiscard]] Rng Fork(std::uint64_t stream) const;

 private:
  std::uint64_t seed_;
  std::array<std::uint64_t, 4> s_;
};

}  // namespace regrasp::base
