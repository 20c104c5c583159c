#include "rtwave/accel/blas.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace rtwave {

namespace {

struct BuildNode {
  Aabb bounds;
  uint32_t first = 0, count = 0;       // leaf: range in leafOrder_
  uint32_t left = 0, right = 0;        // inner: build-node indices
  bool leaf = true;
};

struct Bin {
  Aabb bounds;
  uint32_t count = 0;
};

// Spatial splits stop this far above kMaxBlasDepth, leaving the levels below to object splits.
constexpr uint32_t kMaxSpatialSplitDepth = kMaxBlasDepth - 16;

struct SpatialBin {
  Aabb bounds;
  uint32_t entries = 0, exits = 0;  // references whose first / last slab this is
};

// The bin of a centroid at `scaled` = (centroid - lo) * scale. NaN (an infinite offset times a zero
// scale, when an extent overflows float) goes to bin 0: converting it to an integer is undefined.
uint32_t binOf(float scaled, uint32_t bins) {
  if (!(scaled >= 0.0f)) return 0;
  return scaled < float(bins - 1) ? uint32_t(scaled) : bins - 1;
}

// A triangle's part in one leaf: the whole triangle, or with spatial splits the piece of it within
// the planes that cut it; `box` bounds that piece, `centroid` is the box's centre.
struct Ref {
  Aabb box;
  Vec3 centroid;
  uint32_t triangle;
};

class Builder {
 public:
  Builder(const Mesh& mesh, const BlasBuildSettings& s) : mesh_(mesh), s_(s) {
    s_.bins = std::clamp<uint32_t>(s_.bins, 2, 64);
    s_.spatialBins = std::clamp<uint32_t>(s_.spatialBins, 2, 64);
    s_.maxLeafSize = std::max<uint32_t>(s_.maxLeafSize, 1);
  }

  Blas build() {
    Blas out;
    const uint32_t n = uint32_t(mesh_.triangleCount());
    nodes_.reserve(2 * size_t(n) / std::max<uint32_t>(1, s_.maxLeafSize / 2) + 1);
    nodes_.push_back({});
    // Each task owns its references and carries their bounds and centroid bounds, computed by the
    // parent's split, and `spare`: the references spatial splits may still add in its subtree.
    struct Task {
      uint32_t node, depth;
      std::vector<Ref> refs;
      Aabb bounds, centroids;
      size_t spare;
    };
    const double budget = s_.spatialSplits ? std::clamp(double(s_.spatialSplitBudget), 0.0, 4.0) : 0.0;
    Task root{0, 0, {}, {}, {}, size_t(budget * double(n))};
    root.refs.resize(n);
    for (uint32_t t = 0; t < n; ++t) {
      Ref& r = root.refs[t];
      for (const Vec3& v : vertices(t)) r.box.grow(v);
      r.centroid = r.box.center();
      r.triangle = t;
      root.bounds.grow(r.box);
      root.centroids.grow(r.centroid);
    }
    rootArea_ = std::max(root.bounds.area(), 1e-30f);
    std::vector<Task> stack;
    stack.push_back(std::move(root));
    while (!stack.empty()) {
      Task task = std::move(stack.back());
      stack.pop_back();
      out.maxDepth = std::max(out.maxDepth, task.depth);
      nodes_[task.node].bounds = padBounds(task.bounds);
      Split split = findSplit(task.refs, task.bounds, task.centroids, task.depth, task.spare);
      if (split.leaf) {
        nodes_[task.node].first = uint32_t(leafOrder_.size());
        nodes_[task.node].count = uint32_t(task.refs.size());
        for (const Ref& r : task.refs) leafOrder_.push_back(r.triangle);
        continue;
      }
      const uint32_t left = uint32_t(nodes_.size()), right = left + 1;
      nodes_.push_back({});
      nodes_.push_back({});
      nodes_[task.node].leaf = false;
      nodes_[task.node].left = left;
      nodes_[task.node].right = right;
      // What is left of the budget goes to the halves by their references, so that the first subtree
      // built cannot spend the others' share.
      const size_t spare = task.spare - split.duplicates, leftRefs = split.left.size();
      const size_t leftSpare = size_t(double(spare) * double(leftRefs) / double(leftRefs + split.right.size()));
      stack.push_back({right, task.depth + 1, std::move(split.right), split.rightBounds, split.rightCentroids, spare - leftSpare});
      stack.push_back({left, task.depth + 1, std::move(split.left), split.leftBounds, split.leftCentroids, leftSpare});
    }

    out.bounds = nodes_[0].bounds;
    out.triangles.resize(leafOrder_.size());
    for (size_t i = 0; i < leafOrder_.size(); ++i) {
      const uint32_t t = leafOrder_[i];
      BvhTriangle& tri = out.triangles[i];
      const std::array<Vec3, 3> v = vertices(t);
      for (int a = 0; a < 3; ++a) {
        tri.v0[a] = v[0][a];
        tri.v1[a] = v[1][a];
        tri.v2[a] = v[2][a];
      }
      tri.primitive = t;
      tri.pad1 = tri.pad2 = 0;
    }
    measure(out);
    emit(out);
    return out;
  }

 private:
  struct Split {
    bool leaf = true;
    std::vector<Ref> left, right;
    size_t duplicates = 0;  // references crossing a spatial split's plane, now on both sides
    Aabb leftBounds, rightBounds, leftCentroids, rightCentroids;
  };

  struct SpatialSplit {
    float cost = std::numeric_limits<float>::infinity();
    int axis = -1;
    float plane = 0;
    Aabb leftBounds, rightBounds;  // of the bins on either side
    uint32_t leftCount = 0, rightCount = 0;
  };

  std::array<Vec3, 3> vertices(uint32_t t) const {
    return {mesh_.positions[mesh_.indices[3 * t]], mesh_.positions[mesh_.indices[3 * t + 1]],
            mesh_.positions[mesh_.indices[3 * t + 2]]};
  }

  float splitCost(float leftArea, uint32_t leftCount, float rightArea, uint32_t rightCount, float parentArea) const {
    return s_.traversalCost +
           s_.intersectionCost * (leftArea * float(leftCount) + rightArea * float(rightCount)) / parentArea;
  }

  // Chooses the cheapest binned cut of the references' centroids over all three axes (one pass bins
  // all three), a spatial split where that is cheaper still, or a leaf; splits `refs` between the
  // halves, with their bounds.
  Split findSplit(const std::vector<Ref>& refs, const Aabb& bounds, const Aabb& centroidBounds, uint32_t depth, size_t spare) {
    Split result;
    const uint32_t count = uint32_t(refs.size());
    if (count <= 1) return result;
    const float leafCost = s_.intersectionCost * float(count);
    const float parentArea = std::max(bounds.area(), 1e-30f);
    const uint32_t bins = s_.bins;
    const Vec3 extent = centroidBounds.extent();
    float scale[3];
    for (int a = 0; a < 3; ++a) scale[a] = extent[a] > 0 ? float(bins) / extent[a] : 0.0f;
    auto& bin = bins_;  // reset only the bins in use: zeroing all 3 x 64 per node dominated the build
    for (auto& axisBins : bin) std::fill(axisBins.begin(), axisBins.begin() + bins, Bin{});
    for (const Ref& r : refs)
      for (int a = 0; a < 3; ++a) {
        const uint32_t b = binOf((r.centroid[a] - centroidBounds.lo[a]) * scale[a], bins);
        bin[a][b].count++;
        bin[a][b].bounds.grow(r.box);
      }
    float bestCost = std::numeric_limits<float>::infinity();
    int bestAxis = -1;
    uint32_t bestCut = 0;
    for (int axis = 0; axis < 3; ++axis) {
      if (!(extent[axis] > 0)) continue;
      // rightArea[c] / rightCount[c]: the bins from c to the end.
      std::array<float, 64> rightArea;
      std::array<uint32_t, 64> rightCount;
      Aabb acc;
      uint32_t accCount = 0;
      for (uint32_t b = bins - 1; b > 0; --b) {
        acc.grow(bin[axis][b].bounds);
        accCount += bin[axis][b].count;
        rightArea[b] = acc.area();
        rightCount[b] = accCount;
      }
      acc = {};
      accCount = 0;
      for (uint32_t cut = 1; cut < bins; ++cut) {
        acc.grow(bin[axis][cut - 1].bounds);
        accCount += bin[axis][cut - 1].count;
        if (accCount == 0 || rightCount[cut] == 0) continue;
        const float cost = splitCost(acc.area(), accCount, rightArea[cut], rightCount[cut], parentArea);
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = axis;
          bestCut = cut;
        }
      }
    }
    Aabb objectLeft, objectRight;
    if (bestAxis >= 0)
      for (uint32_t b = 0; b < bins; ++b) (b < bestCut ? objectLeft : objectRight).grow(bin[bestAxis][b].bounds);

    // Spatial splits only where the object split's halves overlap by a noticeable part of the root
    // (Stich et al. 2009, section 4.5), so that most nodes pay nothing for them, or where a node too
    // large for a leaf has no object split that beats one (halves side by side yet each as large as
    // the node: long parallel triangles).
    if (spare > 0 && depth < kMaxSpatialSplitDepth && bounds.finite() && isFinite(bounds.extent())) {
      const Aabb overlap{max(objectLeft.lo, objectRight.lo), min(objectLeft.hi, objectRight.hi)};
      const bool noGain = count > s_.maxLeafSize && !(bestCost < leafCost);
      if (bestAxis < 0 || noGain || overlap.area() > s_.spatialSplitAlpha * rootArea_) {
        const SpatialSplit spatial = findSpatialSplit(refs, bounds, parentArea);
        if (spatial.axis >= 0 && spatial.cost < bestCost && (spatial.cost < leafCost || count > s_.maxLeafSize) &&
            spatial.leftCount + spatial.rightCount - count <= spare && splitSpatially(refs, spatial, parentArea, spare, result))
          return result;
      }
    }

    if (bestAxis >= 0 && (bestCost < leafCost || count > s_.maxLeafSize)) {
      const float lo = centroidBounds.lo[bestAxis], sc = scale[bestAxis];
      result.leaf = false;
      for (const Ref& r : refs) {
        const bool left = binOf((r.centroid[bestAxis] - lo) * sc, bins) < bestCut;
        (left ? result.left : result.right).push_back(r);
      }
      finishHalves(result);
      return result;
    }
    if (count <= s_.maxLeafSize) return result;
    // Too many triangles with identical centroids for a leaf: split them in half.
    result.leaf = false;
    result.left.assign(refs.begin(), refs.begin() + count / 2);
    result.right.assign(refs.begin() + count / 2, refs.end());
    finishHalves(result);
    return result;
  }

  static void finishHalves(Split& split) {
    for (const Ref& r : split.left) {
      split.leftBounds.grow(r.box);
      split.leftCentroids.grow(r.centroid);
    }
    for (const Ref& r : split.right) {
      split.rightBounds.grow(r.box);
      split.rightCentroids.grow(r.centroid);
    }
  }

  // Plane k of `bins` equal slabs of `bounds` along `axis`; the same expression for the binning and
  // the split, so a reference is clipped at the plane it is counted against.
  static float planeOf(const Aabb& bounds, int axis, uint32_t k, uint32_t bins) {
    if (k >= bins) return bounds.hi[axis];
    return bounds.lo[axis] + (bounds.hi[axis] - bounds.lo[axis]) * (float(k) / float(bins));
  }

  // Whether edge p..q crosses the plane at `plane` on `axis` (its ends strictly on either side), and
  // where: exactly on the plane, the other coordinates rounded.
  static bool edgeCrossing(const Vec3& p, const Vec3& q, int axis, float plane, Vec3& at) {
    if (!((p[axis] < plane && q[axis] > plane) || (p[axis] > plane && q[axis] < plane))) return false;
    at = p + (q - p) * ((plane - p[axis]) / (q[axis] - p[axis]));
    at[axis] = plane;
    return true;
  }

  // The box of the part of triangle t between planes lo and hi on `axis`, within `within` (the
  // reference's box so far). Conservative: the clip points' other coordinates round, so those sides are
  // padded by 2^-20 of the triangle's largest coordinate there (several ulps of the interpolation's
  // error), then cut back to `within`; on `axis` the points are exact (vertices, or set to the plane).
  Aabb clip(uint32_t t, int axis, float lo, float hi, const Aabb& within) const {
    const std::array<Vec3, 3> v = vertices(t);
    Aabb out = within;
    out.lo[axis] = std::max(out.lo[axis], lo);
    out.hi[axis] = std::min(out.hi[axis], hi);
    Aabb piece;
    for (int e = 0; e < 3; ++e) {
      const Vec3 p = v[e], q = v[(e + 1) % 3];
      if (p[axis] >= lo && p[axis] <= hi) piece.grow(p);
      for (const float plane : {lo, hi}) {
        Vec3 x;
        if (!edgeCrossing(p, q, axis, plane, x)) continue;
        if (!isFinite(x)) return out;
        piece.grow(x);
      }
    }
    if (piece.empty()) return out;
    for (int a = 0; a < 3; ++a) {
      float pad = 0;
      if (a != axis) pad = std::max({std::abs(v[0][a]), std::abs(v[1][a]), std::abs(v[2][a])}) * 0x1p-20f;
      out.lo[a] = std::max(out.lo[a], piece.lo[a] - pad);
      out.hi[a] = std::min(out.hi[a], piece.hi[a] + pad);
    }
    return out;
  }

  // The cheapest of the planes between spatialBins equal slabs of the node's bounds per axis: each
  // reference enters at its first slab and exits at its last, and adds to each slab it crosses the
  // part of its triangle there (clip, but each plane's crossing points found once for the two slabs
  // beside it). A slab's vertex is placed by the binning's rounding, which only sways the estimate:
  // the references of the chosen split are clipped exactly.
  SpatialSplit findSpatialSplit(const std::vector<Ref>& refs, const Aabb& bounds, float parentArea) {
    SpatialSplit best;
    const uint32_t bins = s_.spatialBins;
    for (int axis = 0; axis < 3; ++axis) {
      const float lo = bounds.lo[axis], width = bounds.hi[axis] - lo;
      if (!(width > 0)) continue;
      const float scale = float(bins) / width;
      auto& bin = spatialBins_;
      std::fill(bin.begin(), bin.begin() + bins, SpatialBin{});
      std::array<float, 65> planes;
      for (uint32_t k = 0; k <= bins; ++k) planes[k] = planeOf(bounds, axis, k, bins);
      for (const Ref& r : refs) {
        const uint32_t first = binOf((r.box.lo[axis] - lo) * scale, bins);
        const uint32_t last = std::max(first, binOf((r.box.hi[axis] - lo) * scale, bins));
        bin[first].entries++;
        bin[last].exits++;
        if (first == last) {
          bin[first].bounds.grow(r.box);
          continue;
        }
        const std::array<Vec3, 3> v = vertices(r.triangle);
        std::array<Aabb, 64>& piece = pieces_;
        for (uint32_t b = first; b <= last; ++b) piece[b] = {};
        for (const Vec3& p : v) piece[std::clamp(binOf((p[axis] - lo) * scale, bins), first, last)].grow(p);
        for (uint32_t k = first + 1; k <= last; ++k) {
          const float plane = planes[k];
          for (int e = 0; e < 3; ++e) {
            Vec3 x;
            if (!edgeCrossing(v[e], v[(e + 1) % 3], axis, plane, x)) continue;
            piece[k - 1].grow(x);
            piece[k].grow(x);
          }
        }
        for (uint32_t b = first; b <= last; ++b) {
          Aabb box = r.box;
          box.lo[axis] = std::max(box.lo[axis], planes[b]);
          box.hi[axis] = std::min(box.hi[axis], planes[b + 1]);
          if (!piece[b].empty()) {
            box.lo = max(box.lo, piece[b].lo);
            box.hi = min(box.hi, piece[b].hi);
          }
          if (!box.empty()) bin[b].bounds.grow(box);
        }
      }
      std::array<float, 64> rightArea;
      std::array<uint32_t, 64> rightCount;
      Aabb acc;
      uint32_t accCount = 0;
      for (uint32_t b = bins - 1; b > 0; --b) {
        acc.grow(bin[b].bounds);
        accCount += bin[b].exits;
        rightArea[b] = acc.area();
        rightCount[b] = accCount;
      }
      acc = {};
      accCount = 0;
      for (uint32_t cut = 1; cut < bins; ++cut) {
        acc.grow(bin[cut - 1].bounds);
        accCount += bin[cut - 1].entries;
        // A plane every reference crosses still pays where it halves their boxes (long diagonal
        // triangles); the budget and kMaxSpatialSplitDepth bound how often that can repeat.
        if (accCount == 0 || rightCount[cut] == 0) continue;
        const float cost = splitCost(acc.area(), accCount, rightArea[cut], rightCount[cut], parentArea);
        if (cost < best.cost) {
          best.cost = cost;
          best.axis = axis;
          best.plane = planes[cut];
          best.leftCount = accCount;
          best.rightCount = rightCount[cut];
          Aabb right;
          for (uint32_t b = cut; b < bins; ++b) right.grow(bin[b].bounds);
          best.leftBounds = acc;
          best.rightBounds = right;
        }
      }
    }
    return best;
  }

  // Splits `refs` at the spatial plane. A reference crossing it goes to both sides, clipped, unless
  // keeping it whole on one side costs less (reference unsplitting, Stich et al. section 4.4).
  // False when one side would be empty after all, or the budget would not hold it.
  bool splitSpatially(const std::vector<Ref>& refs, const SpatialSplit& split, float parentArea, size_t spare, Split& result) {
    const int axis = split.axis;
    const float plane = split.plane;
    Aabb leftBox = split.leftBounds, rightBox = split.rightBounds;
    uint32_t leftCount = split.leftCount, rightCount = split.rightCount;
    std::vector<Ref> left, right;
    size_t duplicates = 0;
    for (const Ref& r : refs) {
      if (r.box.hi[axis] <= plane) {
        left.push_back(r);
      } else if (r.box.lo[axis] >= plane) {
        right.push_back(r);
      } else {
        Aabb wholeLeft = leftBox, wholeRight = rightBox;
        wholeLeft.grow(r.box);
        wholeRight.grow(r.box);
        // The binned counts hold this reference on both sides, unless their rounding placed it on one.
        const uint32_t leftOthers = std::max(leftCount, 1u) - 1, rightOthers = std::max(rightCount, 1u) - 1;
        const float splitCostNow = splitCost(leftBox.area(), leftCount, rightBox.area(), rightCount, parentArea);
        const float keepLeft = splitCost(wholeLeft.area(), leftCount, rightBox.area(), rightOthers, parentArea);
        const float keepRight = splitCost(leftBox.area(), leftOthers, wholeRight.area(), rightCount, parentArea);
        if (keepLeft < splitCostNow && keepLeft <= keepRight) {
          left.push_back(r);
          leftBox = wholeLeft;
          rightCount = rightOthers;
        } else if (keepRight < splitCostNow) {
          right.push_back(r);
          rightBox = wholeRight;
          leftCount = leftOthers;
        } else {
          Ref l = r, h = r;
          l.box = clip(r.triangle, axis, r.box.lo[axis], plane, r.box);
          h.box = clip(r.triangle, axis, plane, r.box.hi[axis], r.box);
          l.centroid = l.box.center();
          h.centroid = h.box.center();
          left.push_back(l);
          right.push_back(h);
          ++duplicates;
        }
      }
    }
    if (left.empty() || right.empty() || duplicates > spare) return false;
    result.leaf = false;
    result.duplicates = duplicates;
    result.left = std::move(left);
    result.right = std::move(right);
    finishHalves(result);
    return true;
  }

  // The SAH cost of the binary tree, and the height of every build node (edges to its deepest leaf).
  void measure(Blas& out) {
    const float rootArea = std::max(nodes_[0].bounds.area(), 1e-30f);
    heights_.assign(nodes_.size(), 0);
    double cost = 0;
    // Children come after their parents, so a reverse sweep sees children first.
    for (size_t k = nodes_.size(); k-- > 0;) {
      const BuildNode& b = nodes_[k];
      if (b.leaf) {
        cost += s_.intersectionCost * b.count * b.bounds.area() / rootArea;
        if (b.count > 0) ++out.leafCount;
        continue;
      }
      cost += s_.traversalCost * b.bounds.area() / rootArea;
      heights_[k] = std::max(heights_[b.left], heights_[b.right]) + 1;
    }
    if (nodes_[0].leaf) cost += s_.traversalCost;  // the root node a one-leaf mesh still has
    out.sahCost = cost;
  }

  // Collapses the binary tree into kBlasWidth-wide nodes: each node takes its two children and keeps
  // opening the inner child of largest area while it has room, as long as the traversal stack stays
  // within kMaxBlasDepth: a path that already holds `pushed` entries when it enters a node pushes at most
  // (children - 1) there and, below an inner child c, no more than the binary tree would (heights_[c]).
  void emit(Blas& out) {
    struct Item {
      uint32_t build, gpu, pushed;
    };
    out.nodes.push_back({});
    std::vector<Item> stack{{0, 0, 0}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      std::vector<uint32_t> children;
      if (nodes_[item.build].leaf) children = {item.build};
      else children = {nodes_[item.build].left, nodes_[item.build].right};
      while (children.size() < kBlasWidth) {
        int open = -1;
        for (size_t c = 0; c < children.size(); ++c) {
          const BuildNode& b = nodes_[children[c]];
          if (b.leaf || (open >= 0 && !(b.bounds.area() > nodes_[children[open]].bounds.area()))) continue;
          // Opening c: one child more at this node, c's children in its place.
          uint32_t deepest = std::max(heights_[b.left], heights_[b.right]);
          for (size_t o = 0; o < children.size(); ++o)
            if (o != c) deepest = std::max(deepest, heights_[children[o]]);
          if (item.pushed + uint32_t(children.size()) + deepest <= kMaxBlasDepth) open = int(c);
        }
        if (open < 0) break;
        const BuildNode& b = nodes_[children[open]];
        children[open] = b.left;
        children.insert(children.begin() + open + 1, b.right);
      }
      Aabb boxes[kBlasWidth];
      uint8_t meta[kBlasWidth];
      uint32_t refs[kBlasWidth];
      const uint32_t pushed = item.pushed + uint32_t(children.size()) - 1;
      for (uint32_t c = 0; c < kBlasWidth; ++c) {
        meta[c] = kWideEmpty;
        refs[c] = kEmptyChild;
        if (c >= children.size()) continue;
        const BuildNode& b = nodes_[children[c]];
        if (b.leaf && b.count == 0) continue;  // an empty mesh's root
        boxes[c] = b.bounds;
        if (b.leaf) {
          meta[c] = uint8_t(b.count);
          refs[c] = b.first;
        } else {
          meta[c] = 0;
          refs[c] = uint32_t(out.nodes.size());
          out.nodes.push_back({});
          stack.push_back({children[c], refs[c], pushed});
        }
      }
      out.nodes[item.gpu] = makeWideNode(boxes, meta, refs);
    }
  }

  const Mesh& mesh_;
  BlasBuildSettings s_;
  std::vector<uint32_t> leafOrder_;  // the triangle of every leaf reference, leaf by leaf
  std::vector<BuildNode> nodes_;
  std::array<std::array<Bin, 64>, 3> bins_;
  std::array<SpatialBin, 64> spatialBins_;
  std::array<Aabb, 64> pieces_;  // findSpatialSplit's per-slab parts of one triangle
  float rootArea_ = 1;
  std::vector<uint32_t> heights_;
};

}  // namespace

Blas buildBlas(const Mesh& mesh, const BlasBuildSettings& settings) { return Builder(mesh, settings).build(); }

}  // namespace rtwave
