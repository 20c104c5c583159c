#include "rtwave/accel/tlas.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "rtwave/error.h"

namespace rtwave {

namespace {

// Spreads the low 10 bits of v so that two zero bits separate each.
uint32_t expandBits(uint32_t v) {
  v = (v * 0x00010001u) & 0xFF0000FFu;
  v = (v * 0x00000101u) & 0x0F00F00Fu;
  v = (v * 0x00000011u) & 0xC30C30C3u;
  v = (v * 0x00000005u) & 0x49249249u;
  return v;
}

}  // namespace

float mortonScale(float extent) {
  if (!(extent > 0) || !std::isfinite(extent)) return 0.0f;
  int exponent = 0;
  std::frexp(extent, &exponent);  // extent = m * 2^exponent, m in [0.5, 1)
  return std::ldexp(1.0f, 10 - exponent);
}

uint32_t mortonCode(Vec3 centre, Vec3 lo, Vec3 scale) {
  uint32_t q[3];
  for (int a = 0; a < 3; ++a) {
    // A flat (or overflowing) axis has scale 0 and is not multiplied: centre - lo may be infinite there.
    const float cell = scale[a] == 0.0f ? 0.0f : std::max((centre[a] - lo[a]) * scale[a], 0.0f);
    q[a] = std::min(1023u, uint32_t(cell));
  }
  return (expandBits(q[0]) << 2) | (expandBits(q[1]) << 1) | expandBits(q[2]);
}

uint32_t nextPowerOfTwo(uint32_t n) {
  uint32_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

TlasBuild buildTlas(std::span<const Mat3x4> objectToWorld, std::span<const Aabb> objectBounds) {
  const size_t n = objectToWorld.size();
  if (n == 0) throw Error("a TLAS needs at least one instance");
  if (n > kMaxInstances)
    throw Error("the scene has " + std::to_string(n) + " instances, over rtwave's TLAS limit of " +
                std::to_string(kMaxInstances));
  TlasBuild t;
  t.instanceCount = uint32_t(n);
  t.paddedCount = nextPowerOfTwo(t.instanceCount);
  while ((1u << t.depth) < t.paddedCount) ++t.depth;

  t.worldBounds.resize(n);
  Aabb centroids;
  for (size_t i = 0; i < n; ++i) {
    t.worldBounds[i] = padBounds(transformAabb(objectToWorld[i], objectBounds[i]));
    // An instance whose bounds overflow float (or hold a NaN) cannot be placed: it counts as empty.
    if (!t.worldBounds[i].finite()) t.worldBounds[i] = Aabb{};
    if (!t.worldBounds[i].empty()) centroids.grow(t.worldBounds[i].center());
  }
  if (centroids.empty()) centroids = {{0, 0, 0}, {0, 0, 0}};
  t.centroidLo = centroids.lo;
  const Vec3 extent = centroids.extent();
  t.centroidScale = {mortonScale(extent.x), mortonScale(extent.y), mortonScale(extent.z)};

  t.mortonCodes.resize(n);
  std::vector<std::pair<uint32_t, uint32_t>> keys(t.paddedCount, {kSentinel, kSentinel});
  for (uint32_t i = 0; i < n; ++i) {
    // An empty instance (no triangles) sorts with the padding, never hit.
    t.mortonCodes[i] = t.worldBounds[i].empty() ? kSentinel - 1 : mortonCode(t.worldBounds[i].center(), t.centroidLo, t.centroidScale);
    keys[i] = {t.mortonCodes[i], i};
  }
  // Keys are unique (the index breaks ties), so any correct sort, the GPU's bitonic one included,
  // gives this order.
  std::sort(keys.begin(), keys.end());
  t.sortedCodes.resize(t.paddedCount);
  t.sortedInstances.resize(t.paddedCount);
  for (uint32_t i = 0; i < t.paddedCount; ++i) {
    t.sortedCodes[i] = keys[i].first;
    t.sortedInstances[i] = keys[i].second;
  }

  // Bottom-up refit, one level at a time as on the GPU.
  const uint32_t inner = t.paddedCount - 1;
  t.nodes.assign(inner, BvhNode{});
  auto boundsOf = [&](uint32_t heap) -> Aabb {
    if (heap >= inner) {
      const uint32_t instance = t.sortedInstances[heap - inner];
      return instance == kSentinel ? Aabb{} : t.worldBounds[instance];
    }
    Aabb b = childBounds(t.nodes[heap], 0);
    b.grow(childBounds(t.nodes[heap], 1));
    return b;
  };
  for (int level = int(t.depth) - 1; level >= 0; --level) {
    const uint32_t first = (1u << level) - 1, last = (1u << (level + 1)) - 1;
    for (uint32_t k = first; k < last; ++k) {
      setChild(t.nodes[k], 0, boundsOf(2 * k + 1), 0, 0);
      setChild(t.nodes[k], 1, boundsOf(2 * k + 2), 0, 0);
    }
  }
  return t;
}

}  // namespace rtwave
