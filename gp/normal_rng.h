// Portable, deterministic standard normal generator for Monte Carlo (§IX, §X).
// std::normal_distribution's algorithm is implementation-defined, so results would
// differ between standard libraries; std::mt19937_64's output sequence is specified
// by the C++ standard. NormalRng draws uniforms from mt19937_64 (53-bit mantissa) and
// turns them into normals with Marsaglia's polar method (the second value of each pair
// is kept for the next call). Per-run seeds come from sim::MixSeed (sim/run/seeding.h).
#pragma once

#include <cstdint>
#include <random>

namespace fasp::gp {

class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform on [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// One standard normal draw.
  double operator()();

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace fasp::gp
