// A bounding-volume hierarchy over emitters for many-light sampling (Conty Estevez & Kulla 2018, as
// pbrt-v4's BVHLightSampler): each node bounds its emitters' positions, total power and the cone of
// directions they face, so that a shading point can choose among thousands of emitters by how much
// each part of the tree can send it. Built on the CPU when a scene is uploaded; rt_lights.wgsl walks it.
#pragma once

#include <cstdint>
#include <vector>

#include "rtwave/math.h"

namespace rtwave {

// What a group of emitters can send: where they are, their power, and the cone around `w` (of
// half-angle acos(cosTheta)) holding their normals. Diffuse emitters radiate over a further pi/2
// about each normal. Two-sided emitters radiate on both sides of theirs.
struct LightBounds {
  Aabb bounds;
  float phi = 0;
  Vec3 w{0, 0, 1};
  float cosTheta = 1;
  bool twoSided = false;
};

// The bounds of one emissive triangle (world-space corners) of power `phi`; its normal is the
// winding's, cross(p1 - p0, p2 - p0).
LightBounds triangleLightBounds(Vec3 p0, Vec3 p1, Vec3 p2, float phi, bool twoSided);

// The union of two bounds (pbrt-v4's Union of LightBounds and of DirectionCone).
LightBounds unionBounds(const LightBounds& a, const LightBounds& b);

struct LightTree {
  struct Node {
    LightBounds bounds;
    bool leaf = false;
    uint32_t link = 0;  // a leaf: its light's index; otherwise: the second child (the first follows the node)
  };
  std::vector<Node> nodes;       // depth first, the root first; empty without lights
  std::vector<uint32_t> trails;  // per light: bit k set where its path from the root takes the second child at depth k
  uint32_t depth = 0;            // of the deepest leaf (the root's children are at depth 1)
};

// At most this deep, so that a light's path from the root fits one 32-bit trail.
inline constexpr uint32_t kMaxLightTreeDepth = 32;

// The tree over `lights` (each with phi > 0): split where pbrt-v4's surface-area-orientation cost is
// lowest among 12 buckets per axis, by count where the depth would run out or the centres coincide.
LightTree buildLightTree(const std::vector<LightBounds>& lights);

}  // namespace rtwave
