#include "rtwave/accel/bvh_layout.h"

#include <algorithm>
#include <cmath>

namespace rtwave {

namespace {

float powerOfTwo(int e) { return std::ldexp(1.0f, e); }

// The grid of one axis over [lo, hi]: the smallest step 2^e (-100 <= e <= 126, so 2^e and 2^-e are
// normal floats) whose origin, the multiple of it at or below lo, reaches hi within 255 steps, with
// |origin / step| + 255 < 2^24 so that every origin + q * step is exact. Only exact float operations decide it (scaling by powers of two,
// floor, the exact decode), so tlasWiden in tlas_build.wgsl finds the same grid.
int gridOf(float lo, float hi, float& origin) {
  int e = -100;
  const float extent = hi - lo;
  if (extent > 0 && std::isfinite(extent)) e = std::max(e, std::ilogb(extent) - 8);
  for (;; ++e) {
    const float step = powerOfTwo(e), scaled = lo * powerOfTwo(-e);
    // |scaled| < 1: floor by the sign of lo (the product may be a denormal, which GPUs flush).
    const float k = std::abs(scaled) < 1.0f ? (lo < 0 ? -1.0f : 0.0f) : std::floor(scaled);
    origin = k * step;
    if (e >= 126 || (std::abs(k) + 255.0f < 16777216.0f && origin + 255.0f * step >= hi)) return e;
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
    float origin = 0;
    const int e = gridOf(all.lo[a], all.hi[a], origin);
    node.origin[a] = origin;
    node.exponent[a] = uint8_t(e + 127);
    const float step = powerOfTwo(e);
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      if (meta[c] == kWideEmpty) {  // inverted: 255 .. 0
        node.qlo[a][c] = 255;
        node.qhi[a][c] = 0;
        continue;
      }
      // Outwards: the highest plane at or below lo, the lowest at or above hi (found from an
      // estimate by the exact decode, so rounding in the estimate cannot change them).
      const float lo = boxes[c].lo[a], hi = boxes[c].hi[a];
      int ql = int(std::clamp(std::floor((lo - origin) * powerOfTwo(-e)), 0.0f, 255.0f));
      while (ql > 0 && origin + float(ql) * step > lo) --ql;
      while (ql < 255 && origin + float(ql + 1) * step <= lo) ++ql;
      int qh = int(std::clamp(std::ceil((hi - origin) * powerOfTwo(-e)), 0.0f, 255.0f));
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
