// Deterministic per-run seeds (ARCHITECTURE.md "Deterministic randomness"): run k of a
// batch with base seed S uses MixSeed(S, k), so its result does not depend on --jobs and
// `fasp run --seed S --run-index k` replays it exactly.
//   MixSeed(S, k) = SplitMix64(SplitMix64(S) ^ (k + 0x9E3779B97F4A7C15))
// where SplitMix64 is Vigna's finaliser (x += φ; xor-shift-multiply ×2; xor-shift).
#pragma once

#include <cstdint>

namespace fasp::sim {

constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

constexpr std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t run_index) {
  return SplitMix64(SplitMix64(seed) ^ (run_index + 0x9E3779B97F4A7C15ull));
}

}  // namespace fasp::sim
