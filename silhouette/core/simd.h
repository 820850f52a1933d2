// Internal to the library: lane vectors (GCC/Clang vector extensions: SSE2 on any
// x86-64, AVX2 in the target_clones where the CPU has it, NEON on ARM) for the hot loops
// of scan/organizer.cc and floor/. Not part of the library's contract; include it from
// .cc files only (it silences -Wpsabi for them: the helpers are always inlined).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// The helpers are internal and always inlined; their ABI is irrelevant (for the files
// that include this header, which use them alone).
#pragma GCC diagnostic ignored "-Wpsabi"

// Helpers and lambdas are inlined into each target_clones clone of their callers, at
// every optimisation level: a clone compiled for AVX passes 32-byte vectors in
// registers, a default-target function expects them in memory.
#define SILHOUETTE_INLINE __attribute__((always_inline))

namespace silhouette::internal {

// Columns labelled together, one per SIMD lane (GCC/Clang vector extensions: SSE2 on
// any x86-64, AVX2 where the CPU has it, NEON on ARM).
constexpr int kLanes = 8;
// Alignment spelled out: without AVX in the translation unit GCC would align them to 16
// bytes only, while the AVX2 clone of LabelAll() loads them as aligned 32-byte vectors.
typedef float VecF __attribute__((vector_size(4 * kLanes), aligned(4 * kLanes)));
typedef int32_t VecI __attribute__((vector_size(4 * kLanes), aligned(4 * kLanes)));

typedef uint8_t VecB __attribute__((vector_size(kLanes)));

SILHOUETTE_INLINE inline VecF Splat(float v) { return VecF{} + v; }
template <typename V>
SILHOUETTE_INLINE inline V Select(VecI mask, V a, V b) {
  return mask < 0 ? a : b;  // masks are all ones or zero: the sign bit blends
}
template <typename V>
SILHOUETTE_INLINE inline bool Any(V mask) {
  uint64_t words[sizeof(V) / 8];
  std::memcpy(words, &mask, sizeof(mask));
  uint64_t any = 0;
  for (uint64_t w : words) any |= w;
  return any != 0;
}
// Correctly rounded, as std::sqrt; written out because -fmath-errno keeps the compiler
// from vectorising std::sqrt over lanes. Halves by shuffles, not through memory (a
// store-forwarding stall).
SILHOUETTE_INLINE inline VecF Sqrt(VecF v) {
#if defined(__SSE2__)
  typedef float Half __attribute__((vector_size(16)));
  const Half lo = __builtin_shufflevector(v, v, 0, 1, 2, 3);
  const Half hi = __builtin_shufflevector(v, v, 4, 5, 6, 7);
  const Half rlo = reinterpret_cast<Half>(_mm_sqrt_ps(reinterpret_cast<__m128>(lo)));
  const Half rhi = reinterpret_cast<Half>(_mm_sqrt_ps(reinterpret_cast<__m128>(hi)));
  return __builtin_shufflevector(rlo, rhi, 0, 1, 2, 3, 4, 5, 6, 7);
#else
  for (int l = 0; l < kLanes; ++l) v[l] = std::sqrt(v[l]);
  return v;
#endif
}

// Loads kLanes consecutive points (x y z interleaved) as three lane vectors.
SILHOUETTE_INLINE inline void LoadPoints(const Eigen::Vector3f* p, VecF* x, VecF* y, VecF* z) {
  static_assert(kLanes == 8 && sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  // Unaligned, aliasing loads straight into registers (a memcpy into a vector here
  // went through the stack and stalled on store forwarding).
  typedef float Unaligned __attribute__((vector_size(4 * kLanes), aligned(4), may_alias));
  const float* f = p->data();
  const VecF v0 = *reinterpret_cast<const Unaligned*>(f);
  const VecF v1 = *reinterpret_cast<const Unaligned*>(f + 8);
  const VecF v2 = *reinterpret_cast<const Unaligned*>(f + 16);
  const VecF tx = __builtin_shufflevector(v0, v1, 0, 3, 6, 9, 12, 15, 0, 0);
  const VecF ty = __builtin_shufflevector(v0, v1, 1, 4, 7, 10, 13, 0, 0, 0);
  const VecF tz = __builtin_shufflevector(v0, v1, 2, 5, 8, 11, 14, 0, 0, 0);
  *x = __builtin_shufflevector(tx, v2, 0, 1, 2, 3, 4, 5, 10, 13);
  *y = __builtin_shufflevector(ty, v2, 0, 1, 2, 3, 4, 8, 11, 14);
  *z = __builtin_shufflevector(tz, v2, 0, 1, 2, 3, 4, 9, 12, 15);
}

}  // namespace silhouette::internal
