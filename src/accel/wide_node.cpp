#include "rtwave/accel/bvh_layout.h"

#include <algorithm>
#include <cmath>

namespace rtwave {

namespace {

float powerOfTwo(int e) { return std::ldexp(1.0f, e); }

struct Grid {
  float origin, step;
  int e, f;  // step = (4 + f) * 2^(e - 2)
};

// The grid of one axis over [lo, hi]: the smallest step (4 + f) * 2^(e - 2) (f in 0..3,
// -100 <= e <= 126, so every power of two involved is a normal float) whose origin, the multiple of
// 2^(e - 2) at or below lo, reaches hi within 255 steps, with |origin / 2^(e - 2)| + 255 * (4 + f)
// < 2^24 so that every origin + q * step is exact. Only exact float operations decide it (scaling by
// powers of two, floor, small integer products, the exact decode), so tlasWiden in tlas_build.wgsl
// finds the same grid.
Grid gridOf(float lo, float hi) {
  int e = -100;
  const float extent = hi - lo;
  if (extent > 0 && std::isfinite(extent)) e = std::max(e, std::ilogb(extent) - 8);
  for (;; ++e) {
    const float unit = powerOfTwo(e - 2), scaled = lo * powerOfTwo(2 - e);
    // |scaled| < 1: floor by the sign of lo (the product may be a denormal, which GPUs flush).
    const float k = std::abs(scaled) < 1.0f ? (lo < 0 ? -1.0f : 0.0f) : std::floor(scaled);
    const float origin = k * unit;
    for (int f = 0; f < 4; ++f) {
      const float units = float(4 + f), step = units * unit;
      if (e >= 126 || (std::abs(k) + 255.0f * units < 16777216.0f && origin + 255.0f * step >= hi))
        return {origin, step, e, f};
    }
  }
}

}  // namespace

BvhWideNode makeWideNode(const Aabb boxes[kBlasWidth], const uint8_t meta[kBlasWidth], const uint32_t refs[kBlasWidth]) {
  BvhWideNode node{};
  Aabb all;
  for (uint32_t c = 0; c < kBlasWidth; ++c)
    if (meta[c] != kWideEmpty) all.grow(boxes[c]);
  if (all.empty()) all = {{0, 0, 0}, {0, 0, 0}};
  for (int a = 0; a < 3; ++a) {
    const Grid grid = gridOf(all.lo[a], all.hi[a]);
    const float origin = grid.origin, step = grid.step;
    node.origin[a] = origin;
    node.exponent[a] = uint8_t(grid.e + 127);
    node.fractions |= uint8_t(grid.f << (2 * a));
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      if (meta[c] == kWideEmpty) {  // inverted: 255 .. 0
        node.qlo[a][c] = 255;
        node.qhi[a][c] = 0;
        continue;
      }
      // Outwards: the highest plane at or below lo, the lowest at or above hi (found from an
      // estimate by the exact decode, so rounding in the estimate cannot change them).
      const float lo = boxes[c].lo[a], hi = boxes[c].hi[a];
      int ql = int(std::clamp(std::floor((lo - origin) / step), 0.0f, 255.0f));
      while (ql > 0 && origin + float(ql) * step > lo) --ql;
      while (ql < 255 && origin + float(ql + 1) * step <= lo) ++ql;
      int qh = int(std::clamp(std::ceil((hi - origin) / step), 0.0f, 255.0f));
      while (qh < 255 && origin + float(qh) * step < hi) ++qh;
      while (qh > 0 && origin + float(qh - 1) * step >= hi) --qh;
      node.qlo[a][c] = uint8_t(ql);
      node.qhi[a][c] = uint8_t(qh);
    }
  }
  for (uint32_t c = 0; c < kBlasWidth; ++c) {
    node.meta[c] = meta[c];
    node.ref[c] = refs[c];
  }
  return node;
}

}  // namespace rtwave
