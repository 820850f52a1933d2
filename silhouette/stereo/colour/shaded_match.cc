#include "silhouette/stereo/colour/shaded_match.h"

#include <cstdint>
#include <cstring>

#include "silhouette/core/simd.h"

namespace silhouette::internal {
namespace {

// SegmentDistance2 on kLanes pixels at once.
SILHOUETTE_INLINE inline VecF SegmentDistance2(VecF b, VecF g, VecF r, const ShadedRegion& m) {
  VecF k = (b * m.b + g * m.g + r * m.r) * m.inv_norm2;
  k = Select(k < m.gain_min, Splat(m.gain_min), k);
  k = Select(k > m.gain_max, Splat(m.gain_max), k);
  const VecF db = b - k * m.b, dg = g - k * m.g, dr = r - k * m.r;
  VecF s = Select(k < m.tolerance_floor, Splat(m.tolerance_floor), k);
  s = Select(s > 1.0f, Splat(1.0f), s);
  return (db * db + dg * dg + dr * dr) / (s * s);
}

// The label rule of the header for one pixel; `d1` is above tol2 when there is no
// second region.
SILHOUETTE_INLINE inline uint8_t Label(float d0, float d1, float tol2) {
  return std::min(d0, d1) > tol2 ? 0 : d0 <= d1 ? 1 : 2;
}

// Regions by value: the output bytes may alias anything, and references would be
// reloaded for every pixel.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void LabelImage(const cv::Mat& bgr, const ShadedRegion r0, const ShadedRegion r1, bool two,
                float tol2, cv::Mat& labels) {
  typedef uint8_t Bytes32 __attribute__((vector_size(32), aligned(1), may_alias));
  typedef uint8_t Bytes32Reg __attribute__((vector_size(32)));
  const VecI one = VecI{} + 1, two_lanes = VecI{} + 2, zero = VecI{};
  const VecF far = Splat(tol2 + 1);
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = bgr.ptr<uint8_t>(y);
    uint8_t* out = labels.ptr<uint8_t>(y);
    int x = 0;
    // Vector steps read 32 bytes (8 pixels and 8 spare bytes) while they lie in the row.
    for (; 3 * x + 32 <= 3 * bgr.cols; x += kLanes) {
      const Bytes32Reg v = *reinterpret_cast<const Bytes32*>(in + 3 * x);
      const VecB vb = __builtin_shufflevector(v, v, 0, 3, 6, 9, 12, 15, 18, 21);
      const VecB vg = __builtin_shufflevector(v, v, 1, 4, 7, 10, 13, 16, 19, 22);
      const VecB vr = __builtin_shufflevector(v, v, 2, 5, 8, 11, 14, 17, 20, 23);
      const VecF b = __builtin_convertvector(__builtin_convertvector(vb, VecI), VecF);
      const VecF g = __builtin_convertvector(__builtin_convertvector(vg, VecI), VecF);
      const VecF r = __builtin_convertvector(__builtin_convertvector(vr, VecI), VecF);
      const VecF d0 = SegmentDistance2(b, g, r, r0);
      const VecF d1 = two ? SegmentDistance2(b, g, r, r1) : far;
      VecI label = Select(d0 <= d1, one, two_lanes);
      label = Select((d0 > tol2) & (d1 > tol2), zero, label);
      // Labels are 0..2: the low byte of each lane (a shuffle, not lane extraction).
      const Bytes32Reg all = reinterpret_cast<Bytes32Reg>(label);
      const VecB bytes = __builtin_shufflevector(all, all, 0, 4, 8, 12, 16, 20, 24, 28);
      std::memcpy(out + x, &bytes, sizeof(bytes));
    }
    for (; x < bgr.cols; ++x) {
      const float b = in[3 * x], g = in[3 * x + 1], r = in[3 * x + 2];
      const float d0 = internal::SegmentDistance2(b, g, r, r0);
      const float d1 = two ? internal::SegmentDistance2(b, g, r, r1) : tol2 + 1;
      out[x] = Label(d0, d1, tol2);
    }
  }
}

}  // namespace

ShadedRegion MakeShadedRegion(const Rgb& mean, double gain_min, double gain_max,
                              double tolerance_floor) {
  ShadedRegion s;
  s.tolerance_floor = static_cast<float>(tolerance_floor);
  s.r = static_cast<float>(mean.x());
  s.g = static_cast<float>(mean.y());
  s.b = static_cast<float>(mean.z());
  const double n2 = mean.squaredNorm();
  if (n2 >= 1) {
    s.inv_norm2 = static_cast<float>(1 / n2);
    s.gain_min = static_cast<float>(gain_min);
    s.gain_max = static_cast<float>(gain_max);
  }
  return s;
}

cv::Mat ShadedMatchLabels(const cv::Mat& bgr, const std::vector<ShadedRegion>& regions,
                          double tolerance) {
  cv::Mat labels(bgr.size(), CV_8UC1);
  LabelImage(bgr, regions[0], regions.back(), regions.size() > 1,
             static_cast<float>(tolerance * tolerance), labels);
  return labels;
}

}  // namespace silhouette::internal
