// The node and triangle records the GPU traverses (and the CPU reference reads the same way).
// Both are arrays of vec4<f32>/vec4<u32>-sized rows, so WGSL reads them without padding rules.
#pragma once

#include <cstdint>
#include <cstring>

#include "rtwave/math.h"  // Aabb

namespace rtwave {

// A TLAS node holds the bounds of BOTH its children, so one 64-byte fetch decides which to visit.
// Child reference (tlas.h): count == 0 -> ref is an inner node index; count == 1 -> ref is an
// instance; ref == kEmptyChild -> no child (bounds inverted, never hit).
struct BvhNode {
  float leftLo[3];
  uint32_t leftRef;
  float leftHi[3];
  uint32_t leftCount;
  float rightLo[3];
  uint32_t rightRef;
  float rightHi[3];
  uint32_t rightCount;
};
static_assert(sizeof(BvhNode) == 64);

inline constexpr uint32_t kEmptyChild = 0xFFFFFFFFu;
// Bounds of an empty child: inverted and finite, so the slab test rejects them without NaNs.
inline constexpr float kEmptyLo = 1e30f, kEmptyHi = -1e30f;

// A wide node: up to kBlasWidth children, collapsed from a binary tree, in 64 bytes (a binary node of
// the same size held two). The TLAS is traversed in this form; a BLAS is built in it (Blas::nodes) and
// traversed as BlasNode, its first three rows. Child bounds are 8-bit steps on a grid of the node's own:
// per axis a step (1 + f/4) * 2^(exponent - 127), f in 0..3, and an origin that is a multiple of a
// quarter of 2^(exponent - 127), so that origin + q * step is an exact float for every q
// (wideChildBounds): the CPU and any GPU decode the same planes, whatever they fuse. The steps between
// powers of two let a node's grid follow its extent within 25% instead of 100%. Planes are rounded
// outwards, so a child's grid box holds its box.
//   row 0: origin.xyz, meta[4]    row 1: qlo[x][4], qlo[y][4], qlo[z][4], qhi[x][4]
//   row 2: qhi[y][4], qhi[z][4], exponent[3], fractions, 0    row 3: ref[4]
// fractions: f of axis a in bits 2a..2a+1. meta[c]: 0 -> ref[c] is an inner node; 1..15 -> a leaf of
// that many triangles from triangle ref[c]; kWideEmpty -> no child (its grid box is inverted too).
inline constexpr uint32_t kBlasWidth = 4;
inline constexpr uint8_t kWideEmpty = 0xFF;

// A wide node's children: their grid boxes and what each is (meta), rows 0..2 but the last word. Both
// node forms (BvhWideNode, BlasNode) start with it, so one decode serves both.
struct WideChildren {
  float origin[3];
  uint8_t meta[kBlasWidth];
  uint8_t qlo[3][kBlasWidth];
  uint8_t qhi[3][kBlasWidth];
  uint8_t exponent[3];
  uint8_t fractions;
};
static_assert(sizeof(WideChildren) == 44);

struct BvhWideNode : WideChildren {
  uint32_t pad1;
  uint32_t ref[kBlasWidth];
};
static_assert(sizeof(BvhWideNode) == 64);

// The grid step of axis a: the float whose exponent field is exponent[a] and whose two leading
// mantissa bits are f (the same bits rt_scene.wgsl assembles).
inline float wideStep(const WideChildren& node, int a) {
  const uint32_t bits = (uint32_t(node.exponent[a]) << 23) | (((uint32_t(node.fractions) >> (2 * a)) & 3u) << 21);
  float step;
  std::memcpy(&step, &bits, 4);
  return step;
}

// The grid box of child c, as the traversal tests it (the same expression as rt_scene.wgsl).
inline void wideChildBounds(const WideChildren& node, uint32_t c, float lo[3], float hi[3]) {
  for (int a = 0; a < 3; ++a) {
    const float step = wideStep(node, a);
    lo[a] = node.origin[a] + float(node.qlo[a][c]) * step;
    hi[a] = node.origin[a] + float(node.qhi[a][c]) * step;
  }
}

// A node over up to kBlasWidth children (meta[c] == kWideEmpty: none), its grid fitted to their
// union (src/accel/wide_node.cpp; the GPU TLAS build fits its nodes the same way).
BvhWideNode makeWideNode(const Aabb boxes[kBlasWidth], const uint8_t meta[kBlasWidth], const uint32_t refs[kBlasWidth]);

// A triangle in leaf order: its three vertices in object space; v0w carries the triangle's index in
// its mesh (bit pattern of a u32), the other w lanes are zero.
struct BvhTriangle {
  float v0[3];
  uint32_t primitive;
  float v1[3];
  uint32_t pad1;
  float v2[3];
  uint32_t pad2;
};
static_assert(sizeof(BvhTriangle) == 48);

// A BLAS node as the traversal reads it, in 48 bytes: rows 0..2 of its BvhWideNode, with the word
// after the children's boxes holding the record of its first child instead of four child refs. A node's
// children follow one another in slot order from that record: an inner child is one record (its
// node), a leaf child is its triangles, one record each. So a node is three rows, and the triangles
// of a leaf lie beside its siblings.
struct BlasNode : WideChildren {
  uint32_t firstChild;
};
static_assert(sizeof(BlasNode) == 48);

// One record of a scene's BLAS array (SceneAccel::blasRecords); which member it holds follows from the
// node that refers to it.
union BlasRecord {
  BlasNode node;
  BvhTriangle triangle;
};
static_assert(sizeof(BlasRecord) == 48);

// The records child `slot` of `node` spans: 1 for an inner node, its triangle count for a leaf.
inline uint32_t blasChildSpan(uint8_t meta) { return meta == kWideEmpty ? 0u : meta == 0 ? 1u : meta; }

// The record of child `slot`: the node's first child plus the spans of the slots before it.
inline uint32_t blasChildRecord(const BlasNode& node, uint32_t slot) {
  uint32_t record = node.firstChild;
  for (uint32_t c = 0; c < slot; ++c) record += blasChildSpan(node.meta[c]);
  return record;
}

inline uint32_t childRef(const BvhNode& node, int side) { return side == 0 ? node.leftRef : node.rightRef; }
inline uint32_t childCount(const BvhNode& node, int side) { return side == 0 ? node.leftCount : node.rightCount; }

inline Aabb childBounds(const BvhNode& node, int side) {
  const float* lo = side == 0 ? node.leftLo : node.rightLo;
  const float* hi = side == 0 ? node.leftHi : node.rightHi;
  if (lo[0] > hi[0]) return {};
  return {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
}

}  // namespace rtwave
