#include "accel/light_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace rtwave {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kBuckets = 12;

double safeAcos(double c) { return std::acos(std::clamp(c, -1.0, 1.0)); }

// `v` turned by `radians` about the unit `axis` (Rodrigues).
Vec3 rotate(Vec3 v, Vec3 axis, double radians) {
  const float c = float(std::cos(radians)), s = float(std::sin(radians));
  return v * c + cross(axis, v) * s + axis * (dot(axis, v) * (1 - c));
}

// pbrt-v4's EvaluateCost: power x the solid-angle measure of the normals' cone widened by the diffuse
// emission's pi/2 x the surface area, stretched where the node is thin along the split axis.
double splitCost(const LightBounds& b, const Aabb& node, int axis) {
  if (b.bounds.empty()) return 0;
  const double thetaO = safeAcos(b.cosTheta), thetaE = kPi / 2;
  const double thetaW = std::min(thetaO + thetaE, kPi);
  const double sinO = std::sin(thetaO);
  const double mOmega = 2 * kPi * (1 - std::cos(thetaO)) +
                        kPi / 2 * (2 * thetaW * sinO - std::cos(thetaO - 2 * thetaW) - 2 * thetaO * sinO + std::cos(thetaO));
  const Vec3 d = node.extent();
  const double kr = d[axis] > 0 ? std::max({d.x, d.y, d.z}) / d[axis] : 1.0;
  return double(b.phi) * mOmega * kr * double(b.bounds.area());
}

int ceilLog2(size_t n) {
  int k = 0;
  while ((size_t(1) << k) < n) ++k;
  return k;
}

struct Builder {
  const std::vector<LightBounds>& lights;
  LightTree tree;

  // Lights order[first, last) under a node at `depth` reached by `trail`; returns the node's index.
  uint32_t build(std::vector<uint32_t>& order, size_t first, size_t last, uint32_t depth, uint32_t trail) {
    const uint32_t index = uint32_t(tree.nodes.size());
    tree.nodes.emplace_back();
    if (last - first == 1) {
      const uint32_t light = order[first];
      tree.nodes[index] = {lights[light], true, light};
      tree.trails[light] = trail;
      tree.depth = std::max(tree.depth, depth);
      return index;
    }
    const size_t middle = split(order, first, last, depth);
    build(order, first, middle, depth + 1, trail);
    const uint32_t second = build(order, middle, last, depth + 1, trail | (depth < 32 ? 1u << depth : 0u));
    LightTree::Node& node = tree.nodes[index];
    node.bounds = unionBounds(tree.nodes[index + 1].bounds, tree.nodes[second].bounds);
    node.link = second;
    return index;
  }

  // Partitions order[first, last) in two non-empty parts; returns where the second begins.
  size_t split(std::vector<uint32_t>& order, size_t first, size_t last, uint32_t depth) {
    Aabb bounds, centres;
    for (size_t i = first; i < last; ++i) {
      bounds.grow(lights[order[i]].bounds);
      centres.grow(lights[order[i]].bounds.center());
    }
    const Vec3 extent = centres.extent();
    double bestCost = INFINITY;
    int bestAxis = -1, bestBucket = 0;
    const auto bucketOf = [&](uint32_t light, int axis) {
      const float c = lights[light].bounds.center()[axis];
      return std::clamp(int(float(kBuckets) * (c - centres.lo[axis]) / extent[axis]), 0, kBuckets - 1);
    };
    for (int axis = 0; axis < 3; ++axis) {
      if (!(extent[axis] > 0)) continue;
      std::array<LightBounds, kBuckets> buckets{};
      std::array<size_t, kBuckets> counts{};
      for (size_t i = first; i < last; ++i) {
        const int b = bucketOf(order[i], axis);
        buckets[b] = counts[b] == 0 ? lights[order[i]] : unionBounds(buckets[b], lights[order[i]]);
        ++counts[b];
      }
      for (int s = 1; s < kBuckets; ++s) {
        LightBounds below, above;
        size_t nBelow = 0, nAbove = 0;
        for (int b = 0; b < kBuckets; ++b) {
          if (counts[b] == 0) continue;
          LightBounds& side = b < s ? below : above;
          size_t& n = b < s ? nBelow : nAbove;
          side = n == 0 ? buckets[b] : unionBounds(side, buckets[b]);
          n += counts[b];
        }
        // The larger part must still fit under the depth limit, balanced.
        if (nBelow == 0 || nAbove == 0 || depth + 1 + uint32_t(ceilLog2(std::max(nBelow, nAbove))) > kMaxLightTreeDepth)
          continue;
        const double cost = splitCost(below, bounds, axis) + splitCost(above, bounds, axis);
        if (cost < bestCost) bestCost = cost, bestAxis = axis, bestBucket = s;
      }
    }
    if (bestAxis >= 0) {
      const auto mid = std::partition(order.begin() + long(first), order.begin() + long(last),
                                      [&](uint32_t light) { return bucketOf(light, bestAxis) < bestBucket; });
      return size_t(mid - order.begin());
    }
    // By count, along the widest spread of centres (balanced: the depth limit holds).
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    const size_t middle = first + (last - first) / 2;
    std::nth_element(order.begin() + long(first), order.begin() + long(middle), order.begin() + long(last),
                     [&](uint32_t a, uint32_t b) { return lights[a].bounds.center()[axis] < lights[b].bounds.center()[axis]; });
    return middle;
  }
};

}  // namespace

LightBounds triangleLightBounds(Vec3 p0, Vec3 p1, Vec3 p2, float phi, bool twoSided) {
  LightBounds b;
  b.bounds.grow(p0);
  b.bounds.grow(p1);
  b.bounds.grow(p2);
  b.phi = phi;
  const Vec3 n = cross(p1 - p0, p2 - p0);
  const float len = length(n);
  // A degenerate triangle has no normal: it may face anywhere.
  b.w = len > 0 && std::isfinite(len) ? n / len : Vec3{0, 0, 1};
  b.cosTheta = len > 0 && std::isfinite(len) ? 1.0f : -1.0f;
  b.twoSided = twoSided;
  return b;
}

LightBounds unionBounds(const LightBounds& a, const LightBounds& b) {
  if (a.phi <= 0) return b;
  if (b.phi <= 0) return a;
  LightBounds u;
  u.bounds = a.bounds;
  u.bounds.grow(b.bounds);
  u.phi = a.phi + b.phi;
  u.twoSided = a.twoSided || b.twoSided;
  // The cone: the smallest one holding both (pbrt-v4's DirectionCone Union).
  const double thetaA = safeAcos(a.cosTheta), thetaB = safeAcos(b.cosTheta);
  const double thetaD = safeAcos(dot(a.w, b.w));
  if (std::min(thetaD + thetaB, kPi) <= thetaA) {
    u.w = a.w, u.cosTheta = a.cosTheta;
  } else if (std::min(thetaD + thetaA, kPi) <= thetaB) {
    u.w = b.w, u.cosTheta = b.cosTheta;
  } else {
    const double thetaO = (thetaA + thetaD + thetaB) / 2;
    const Vec3 axis = cross(a.w, b.w);
    const float axisLength = length(axis);
    if (thetaO >= kPi || !(axisLength > 0)) {
      u.w = a.w, u.cosTheta = -1;  // the whole sphere
    } else {
      u.w = normalize(rotate(a.w, axis / axisLength, thetaO - thetaA));
      u.cosTheta = float(std::cos(thetaO));
    }
  }
  return u;
}

LightTree buildLightTree(const std::vector<LightBounds>& lights) {
  Builder builder{lights, {}};
  if (lights.empty()) return {};
  builder.tree.trails.assign(lights.size(), 0);
  builder.tree.nodes.reserve(2 * lights.size() - 1);
  std::vector<uint32_t> order(lights.size());
  std::iota(order.begin(), order.end(), 0u);
  builder.build(order, 0, order.size(), 0, 0);
  return std::move(builder.tree);
}

}  // namespace rtwave
