#include "rtwave/accel/blas.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace rtwave {

namespace {

struct BuildNode {
  Aabb bounds;
  uint32_t first = 0, count = 0;       // leaf: range in the reordered triangle list
  uint32_t left = 0, right = 0;        // inner: build-node indices
  bool leaf = true;
};

struct Bin {
  Aabb bounds;
  uint32_t count = 0;
};

// The bin of a centroid at `scaled` = (centroid - lo) * scale. NaN (an infinite offset times a zero
// scale, when an extent overflows float) goes to bin 0: converting it to an integer is undefined.
uint32_t binOf(float scaled, uint32_t bins) {
  if (!(scaled >= 0.0f)) return 0;
  return scaled < float(bins - 1) ? uint32_t(scaled) : bins - 1;
}

class Builder {
 public:
  Builder(const Mesh& mesh, const BlasBuildSettings& s) : mesh_(mesh), s_(s) {
    const size_t n = mesh.triangleCount();
    boxes_.resize(n);
    centroids_.resize(n);
    order_.resize(n);
    for (size_t t = 0; t < n; ++t) {
      Aabb box;
      for (int k = 0; k < 3; ++k) box.grow(mesh.positions[mesh.indices[3 * t + k]]);
      boxes_[t] = box;
      centroids_[t] = box.center();
      order_[t] = uint32_t(t);
    }
    s_.bins = std::clamp<uint32_t>(s_.bins, 2, 64);
    s_.maxLeafSize = std::max<uint32_t>(s_.maxLeafSize, 1);
  }

  Blas build() {
    Blas out;
    const uint32_t n = uint32_t(order_.size());
    nodes_.reserve(2 * size_t(n) / std::max<uint32_t>(1, s_.maxLeafSize / 2) + 1);
    nodes_.push_back({});
    // Each task carries its bounds and centroid bounds, computed by the parent's split.
    struct Task {
      uint32_t node, begin, end, depth;
      Aabb bounds, centroids;
    };
    Task root{0, 0, n, 0, {}, {}};
    for (uint32_t t = 0; t < n; ++t) {
      root.bounds.grow(boxes_[t]);
      root.centroids.grow(centroids_[t]);
    }
    std::vector<Task> stack{root};
    while (!stack.empty()) {
      const Task task = stack.back();
      stack.pop_back();
      out.maxDepth = std::max(out.maxDepth, task.depth);
      nodes_[task.node].bounds = padBounds(task.bounds);
      Split split = findSplit(task.begin, task.end, task.bounds, task.centroids);
      if (split.mid == task.begin) {  // leaf
        nodes_[task.node].first = task.begin;
        nodes_[task.node].count = task.end - task.begin;
        continue;
      }
      const uint32_t left = uint32_t(nodes_.size()), right = left + 1;
      nodes_.push_back({});
      nodes_.push_back({});
      nodes_[task.node].leaf = false;
      nodes_[task.node].left = left;
      nodes_[task.node].right = right;
      stack.push_back({right, split.mid, task.end, task.depth + 1, split.rightBounds, split.rightCentroids});
      stack.push_back({left, task.begin, split.mid, task.depth + 1, split.leftBounds, split.leftCentroids});
    }

    out.bounds = nodes_[0].bounds;
    out.triangles.resize(n);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t t = order_[i];
      BvhTriangle& tri = out.triangles[i];
      const Vec3 v[3] = {mesh_.positions[mesh_.indices[3 * t]], mesh_.positions[mesh_.indices[3 * t + 1]],
                         mesh_.positions[mesh_.indices[3 * t + 2]]};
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
    uint32_t mid;  // first index of the right half; == begin for a leaf
    Aabb leftBounds, rightBounds, leftCentroids, rightCentroids;
  };

  // Chooses the cheapest binned cut over all three axes (one pass over the triangles bins all three),
  // or a leaf; partitions order_[begin, end) and returns both halves' bounds.
  Split findSplit(uint32_t begin, uint32_t end, const Aabb& bounds, const Aabb& centroidBounds) {
    Split result{begin, {}, {}, {}, {}};
    const uint32_t count = end - begin;
    if (count <= 1) return result;
    const float leafCost = s_.intersectionCost * float(count);
    const float parentArea = std::max(bounds.area(), 1e-30f);
    const uint32_t bins = s_.bins;
    const Vec3 extent = centroidBounds.extent();
    float scale[3];
    for (int a = 0; a < 3; ++a) scale[a] = extent[a] > 0 ? float(bins) / extent[a] : 0.0f;
    auto& bin = bins_;  // reset only the bins in use: zeroing all 3 x 64 per node dominated the build
    for (auto& axisBins : bin) std::fill(axisBins.begin(), axisBins.begin() + bins, Bin{});
    for (uint32_t i = begin; i < end; ++i) {
      const uint32_t t = order_[i];
      for (int a = 0; a < 3; ++a) {
        const uint32_t b = binOf((centroids_[t][a] - centroidBounds.lo[a]) * scale[a], bins);
        bin[a][b].count++;
        bin[a][b].bounds.grow(boxes_[t]);
      }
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
        const float cost = s_.traversalCost + s_.intersectionCost *
                                                  (acc.area() * float(accCount) + rightArea[cut] * float(rightCount[cut])) /
                                                  parentArea;
        if (cost < bestCost) {
          bestCost = cost;
          bestAxis = axis;
          bestCut = cut;
        }
      }
    }
    if (bestAxis >= 0 && (bestCost < leafCost || count > s_.maxLeafSize)) {
      for (uint32_t b = 0; b < bins; ++b) (b < bestCut ? result.leftBounds : result.rightBounds).grow(bin[bestAxis][b].bounds);
      const float lo = centroidBounds.lo[bestAxis], sc = scale[bestAxis];
      auto goesLeft = [&](uint32_t t) { return binOf((centroids_[t][bestAxis] - lo) * sc, bins) < bestCut; };
      // Hoare partition that also gathers each side's centroid bounds.
      uint32_t i = begin, j = end;
      while (true) {
        while (i < j && goesLeft(order_[i])) result.leftCentroids.grow(centroids_[order_[i++]]);
        while (i < j && !goesLeft(order_[j - 1])) result.rightCentroids.grow(centroids_[order_[--j]]);
        if (i >= j) break;
        std::swap(order_[i], order_[j - 1]);
      }
      result.mid = i;
      return result;
    }
    if (count <= s_.maxLeafSize) return result;
    // Too many triangles with identical centroids for a leaf: split the range in half.
    result.mid = begin + count / 2;
    for (uint32_t k = begin; k < end; ++k) {
      const uint32_t t = order_[k];
      (k < result.mid ? result.leftBounds : result.rightBounds).grow(boxes_[t]);
      (k < result.mid ? result.leftCentroids : result.rightCentroids).grow(centroids_[t]);
    }
    return result;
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
  std::vector<Aabb> boxes_;
  std::vector<Vec3> centroids_;
  std::vector<uint32_t> order_;
  std::vector<BuildNode> nodes_;
  std::array<std::array<Bin, 64>, 3> bins_;
  std::vector<uint32_t> heights_;
};

}  // namespace

Blas buildBlas(const Mesh& mesh, const BlasBuildSettings& settings) { return Builder(mesh, settings).build(); }

}  // namespace rtwave
