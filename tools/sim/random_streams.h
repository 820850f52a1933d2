// Seeded random streams for the generated scenes: SplitMix64 (Steele, Lea and Flood
// 2014) to spread a seed, and one std::mt19937_64 per (seed, purpose), so that what one
// purpose draws never moves another (changing the clutter draws keeps the room).
// Header-only free functions: thread-safe.
#pragma once

#include <cstdint>
#include <random>

namespace silhouette::sim {

inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Independent random streams per (seed, purpose).
inline std::mt19937_64 Stream(uint64_t seed, uint64_t purpose) {
  return std::mt19937_64(SplitMix64(seed ^ SplitMix64(purpose)));
}

// Uniform in [lo, hi) (lo when they are equal).
inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo == hi ? lo : std::uniform_real_distribution<double>(lo, hi)(rng);
}

}  // namespace silhouette::sim
