#include "rtwave/accel/tlas.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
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


// A subtree while the tree is built: its box as BvhNode stores one (empty: kEmptyLo / kEmptyHi), how a
// parent refers to it, and its height.
struct Cluster {
  float lo[3], hi[3];
  uint32_t ref, count;  // count 1: the instance ref; 0: the node ref
  uint32_t height;
};

Cluster leafCluster(const TlasBuild& t, uint32_t instance) {
  Cluster c{};
  const Aabb& box = t.worldBounds[instance];
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = box.empty() ? kEmptyLo : box.lo[a];
    c.hi[a] = box.empty() ? kEmptyHi : box.hi[a];
  }
  c.ref = instance;
  c.count = 1;
  return c;
}

Cluster emptyCluster() {
  Cluster c{};
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = kEmptyLo;
    c.hi[a] = kEmptyHi;
  }
  c.ref = kEmptyChild;
  return c;
}

void unite(const Cluster& a, const Cluster& b, float lo[3], float hi[3]) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(a.lo[k], b.lo[k]);
    hi[k] = std::max(a.hi[k], b.hi[k]);
  }
}

// Writes node `index` over children a and b and returns the cluster that stands for it.
Cluster makeNode(std::vector<BvhNode>& nodes, uint32_t index, const Cluster& a, const Cluster& b) {
  BvhNode& node = nodes[index];
  const Cluster* children[2] = {&a, &b};
  for (int side = 0; side < 2; ++side) {
    const Cluster& c = *children[side];
    std::memcpy(side == 0 ? node.leftLo : node.rightLo, c.lo, 12);
    std::memcpy(side == 0 ? node.leftHi : node.rightHi, c.hi, 12);
    (side == 0 ? node.leftRef : node.rightRef) = c.ref;
    (side == 0 ? node.leftCount : node.rightCount) = c.count;
  }
  Cluster parent{};
  unite(a, b, parent.lo, parent.hi);
  parent.ref = index;
  parent.count = 0;
  parent.height = std::max(a.height, b.height) + 1;
  return parent;
}

uint32_t ceilLog2(uint32_t n) {
  uint32_t bits = 0;
  while ((1ull << bits) < n) ++bits;
  return bits;
}

// The complete tree over the sorted leaves, refitted bottom up one level at a time as on the GPU.
void buildSweepTree(TlasBuild& t) {
  const uint32_t inner = t.paddedCount - 1;
  t.nodes.assign(std::max(1u, inner), BvhNode{});
  t.height = std::max(1u, t.depth);
  auto clusterAt = [&](uint32_t heap) -> Cluster {
    if (heap >= inner) {
      const uint32_t instance = t.sortedInstances[heap - inner];
      return instance == kSentinel ? emptyCluster() : leafCluster(t, instance);
    }
    Cluster c{};
    const BvhNode& node = t.nodes[heap];
    for (int a = 0; a < 3; ++a) {
      c.lo[a] = std::min(node.leftLo[a], node.rightLo[a]);
      c.hi[a] = std::max(node.leftHi[a], node.rightHi[a]);
    }
    c.ref = heap;
    return c;
  };
  if (inner == 0) {
    makeNode(t.nodes, 0, clusterAt(0), emptyCluster());
    return;
  }
  for (int level = int(t.depth) - 1; level >= 0; --level) {
    const uint32_t first = (1u << level) - 1, last = (1u << (level + 1)) - 1;
    for (uint32_t k = first; k < last; ++k) makeNode(t.nodes, k, clusterAt(2 * k + 1), clusterAt(2 * k + 2));
  }
}

// Among neighbours of equal cost, the nearer in order wins, and of the two at the same distance the
// one cluster i would pair with in a sweep (i ^ 1). Coincident instances (a glTF node graph can place
// 2^20 on one spot) then pair off two by two; the lower place always winning made chains in which
// few pairs were mutual, a round merged almost nothing, and 2^20 of them took 23 rounds over all the
// clusters before the height cap forced the sweep.
uint32_t plocTieRank(uint32_t i, uint32_t j) {
  const uint32_t distance = i > j ? i - j : j - i;
  return 2 * distance - (j == (i ^ 1u) ? 1 : 0);
}

// PLOC over the sorted instances, in rounds exactly as tlasPloc in tlas_build.wgsl runs them. Nodes
// are numbered from the end, so the last merge is node 0, the root.
void buildPlocTree(TlasBuild& t) {
  const uint32_t n = t.instanceCount;
  t.nodes.assign(std::max(1u, n - 1), BvhNode{});
  std::vector<Cluster> clusters(n), next(n);
  for (uint32_t i = 0; i < n; ++i) clusters[i] = leafCluster(t, t.sortedInstances[i]);
  if (n == 1) {
    makeNode(t.nodes, 0, clusters[0], emptyCluster());
    t.height = 1;
    return;
  }
  const uint32_t heightCap = kMaxTlasDepth - ceilLog2(n);
  std::vector<uint32_t> nearest(n);
  uint32_t count = n, nodesLeft = n - 1;
  bool sweep = false;  // no mutual pair within the height cap was left: pair neighbours in order
  while (count > 1) {
    ++t.plocRounds;
    if (!sweep) {
      for (uint32_t i = 0; i < count; ++i) {
        const uint32_t first = i > kPlocRadius ? i - kPlocRadius : 0, last = std::min(count - 1, i + kPlocRadius);
        float best = std::numeric_limits<float>::infinity();
        uint32_t bestJ = i == first ? i + 1 : first;  // any neighbour; replaced unless every cost is inf
        for (uint32_t j = first; j <= last; ++j) {
          if (j == i) continue;
          float lo[3], hi[3];
          unite(clusters[i], clusters[j], lo, hi);
          const float cost = plocCost(lo, hi);
          if (cost < best || (cost == best && plocTieRank(i, j) < plocTieRank(i, bestJ))) {
            best = cost;
            bestJ = j;
          }
        }
        nearest[i] = bestJ;
      }
    }
    // Whether cluster i merges with its partner, and as the lower place (which keeps the new node).
    auto partner = [&](uint32_t i) -> uint32_t {
      if (sweep) return (i ^ 1u) < count ? (i ^ 1u) : i;
      const uint32_t j = nearest[i];
      if (nearest[j] != i || std::max(clusters[i].height, clusters[j].height) + 1 > heightCap) return i;
      return j;
    };
    uint32_t kept = 0, merges = 0;
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t j = partner(i);
      if (j == i) next[kept++] = clusters[i];
      else if (i < j) next[kept++] = makeNode(t.nodes, nodesLeft - 1 - merges++, clusters[i], clusters[j]);
    }
    if (!sweep && merges == 0) sweep = true;
    nodesLeft -= merges;
    count = kept;
    std::swap(clusters, next);
  }
  t.height = clusters[0].height;
}

// Wide node k over binary node k's children, an inner child replaced by its two, then free slots
// filled by opening the largest inner slots (tlasWiden on the GPU).
void widen(TlasBuild& t) {
  t.wideNodes.resize(t.nodes.size());
  for (size_t k = 0; k < t.nodes.size(); ++k) {
    Aabb boxes[kBlasWidth];
    uint8_t meta[kBlasWidth];
    uint32_t refs[kBlasWidth];
    uint32_t slots = 0;
    // No child, or an instance without bounds, takes no slot.
    auto present = [](const BvhNode& node, int side) {
      return childRef(node, side) != kEmptyChild && !childBounds(node, side).empty();
    };
    auto add = [&](const BvhNode& node, int side) {
      if (!present(node, side)) return;
      boxes[slots] = childBounds(node, side);
      meta[slots] = childCount(node, side) == 0 ? 0 : 1;
      refs[slots++] = childRef(node, side);
    };
    for (int side = 0; side < 2; ++side) {
      const BvhNode& node = t.nodes[k];
      if (present(node, side) && childCount(node, side) == 0) {  // an inner child: its two instead
        add(t.nodes[childRef(node, side)], 0);
        add(t.nodes[childRef(node, side)], 1);
      } else {
        add(node, side);
      }
    }
    // Slots left over (a child was an instance) go to the inner slot of largest surface area, which
    // gives way to its two children at the end, until the node is full or holds instances only. Every
    // inner slot still lies two levels down or more, so the stack bound kTlasStackEntries holds.
    while (slots < kBlasWidth) {
      uint32_t open = kBlasWidth;
      float largest = 0;
      for (uint32_t c = 0; c < slots; ++c) {
        if (meta[c] != 0) continue;
        const float lo[3] = {boxes[c].lo.x, boxes[c].lo.y, boxes[c].lo.z}, hi[3] = {boxes[c].hi.x, boxes[c].hi.y, boxes[c].hi.z};
        const float cost = plocCost(lo, hi);
        if (open == kBlasWidth || cost > largest) {
          open = c;
          largest = cost;
        }
      }
      if (open == kBlasWidth) break;
      const BvhNode& inner = t.nodes[refs[open]];
      for (uint32_t c = open; c + 1 < slots; ++c) {
        boxes[c] = boxes[c + 1];
        meta[c] = meta[c + 1];
        refs[c] = refs[c + 1];
      }
      --slots;
      add(inner, 0);
      add(inner, 1);
    }
    for (uint32_t c = slots; c < kBlasWidth; ++c) {
      meta[c] = kWideEmpty;
      refs[c] = kEmptyChild;
    }
    t.wideNodes[k] = makeWideNode(boxes, meta, refs);
  }
}

}  // namespace

float plocCost(const float lo[3], const float hi[3]) {
  float e[3];
  for (int a = 0; a < 3; ++a) {
    uint32_t bits;
    const float extent = std::max(hi[a] - lo[a], 0x1p-60f);
    std::memcpy(&bits, &extent, 4);
    bits &= 0xFFFFF800u;  // 12 significant bits: a product of two is exact in float
    std::memcpy(&e[a], &bits, 4);
  }
  return (e[0] * e[1] + e[1] * e[2]) + e[2] * e[0];
}

const char* tlasBuilderName(TlasBuilder builder) { return builder == TlasBuilder::Lbvh ? "lbvh" : "ploc"; }

TlasBuilder parseTlasBuilder(const std::string& name) {
  if (name == "ploc") return TlasBuilder::Ploc;
  if (name == "lbvh") return TlasBuilder::Lbvh;
  throw Error("unknown TLAS builder '" + name + "': choose ploc (clustering, the default) or lbvh (Morton sweep tree)");
}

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

TlasBuild buildTlas(std::span<const Mat3x4> objectToWorld, std::span<const Aabb> objectBounds, TlasBuilder builder) {
  const size_t n = objectToWorld.size();
  if (n == 0) throw Error("a TLAS needs at least one instance");
  if (n > kMaxInstances)
    throw Error("the scene has " + std::to_string(n) + " instances, over rtwave's TLAS limit of " +
                std::to_string(kMaxInstances));
  TlasBuild t;
  t.builder = builder;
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

  if (builder == TlasBuilder::Lbvh) buildSweepTree(t);
  else buildPlocTree(t);
  widen(t);
  return t;
}

}  // namespace rtwave
