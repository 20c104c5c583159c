#include "cpu/reference_tracer.h"

namespace rtwave::cpu {

namespace {

struct StackEntry {
  uint32_t ref;
  uint32_t count;  // 0: inner node; BLAS: > 0 a leaf of count triangles; TLAS: 1 the instance ref
  float t;         // entry distance when pushed; re-culled against the closest hit on pop
};

constexpr float kInf = std::numeric_limits<float>::infinity();

template <bool AnyHit>
class Traversal {
 public:
  Traversal(const SceneAccel& accel, const Ray& ray, uint32_t mask, TraceCounters* counters)
      : a_(accel), ray_(ray), mask_(mask), counters_(counters) {
    best_.t = ray.tMax;
  }

  Hit run() {
    const BoxRay boxRay = prepareBoxRay(ray_.origin, ray_.direction, ray_.tMin);
    StackEntry stack[kTlasStackEntries];
    int sp = 0;
    uint32_t cur = 0, curCount = 0;  // the root node
    for (;;) {
      bool descended = false;
      if (curCount > 0) {
        if (traceInstance(cur)) return best_;
      } else {
        count(counters_ ? &counters_->nodes : nullptr);
        count(counters_ ? &counters_->tlasNodes : nullptr);
        const BvhWideNode& node = a_.tlas.wideNodes[cur];
        descended = visitWide(node, [&](uint32_t slot) { return node.ref[slot]; }, boxRay, stack, sp, cur, curCount);
      }
      if (descended) continue;
      if (!pop(stack, sp, cur, curCount)) return best_;
    }
  }

 private:
  static void count(uint64_t* c) {
    if (c != nullptr) ++*c;
  }

  // Descent into a wide node's children (TLAS and BLAS alike; childRef(slot) is the TLAS node or
  // instance, or the BLAS record, of a child): those hit in the order of their visit keys (wideVisitKey:
  // nearest entry first); the first becomes (cur, curCount), the others are pushed last first, each with
  // its entry distance.
  template <class ChildRef>
  bool visitWide(const WideChildren& node, ChildRef childRef, const BoxRay& boxRay, StackEntry* stack, int& sp,
                 uint32_t& cur, uint32_t& curCount) const {
    float hitT[kBlasWidth];
    uint32_t hitKey[kBlasWidth];
    uint32_t hits = 0;
    for (uint32_t c = 0; c < kBlasWidth; ++c) {
      if (node.meta[c] == kWideEmpty) continue;
      float lo[3], hi[3];
      wideChildBounds(node, c, lo, hi);
      float exit;
      const float t = intersectBox(boxRay, lo, hi, best_.t, exit);
      if (t == kInf) continue;
      const uint32_t key = wideVisitKey(AnyHit, boxRay.tMin, t, exit, c);
      uint32_t k = hits++;
      for (; k > 0 && hitKey[k - 1] > key; --k) {
        hitT[k] = hitT[k - 1];
        hitKey[k] = hitKey[k - 1];
      }
      hitT[k] = t;
      hitKey[k] = key;
    }
    if (hits == 0) return false;
    for (uint32_t k = hits; k-- > 1;) {
      const uint32_t slot = hitKey[k] & 3u;
      stack[sp++] = {childRef(slot), node.meta[slot], hitT[k]};
    }
    cur = childRef(hitKey[0] & 3u);
    curCount = node.meta[hitKey[0] & 3u];
    return true;
  }

  bool pop(const StackEntry* stack, int& sp, uint32_t& cur, uint32_t& curCount) const {
    while (sp > 0) {
      const StackEntry& e = stack[--sp];
      if (e.t <= best_.t) {
        cur = e.ref;
        curCount = e.count;
        return true;
      }
    }
    return false;
  }

  // Returns true when an any-hit query can stop.
  bool traceInstance(uint32_t instance) {
    const InstanceRecord& rec = a_.instances[instance];
    if ((rec.mask & mask_ & 0xFFu) == 0) return false;
    count(counters_ ? &counters_->instances : nullptr);
    const bool alphaTested = (rec.mask & kInstanceAlphaTested) != 0;
    Vec3 o, d;
    toObjectSpace(rec.worldToObject, ray_, o, d);
    const BoxRay boxRay = prepareBoxRay(o, d, ray_.tMin);
    const TriangleRay triRay = prepareTriangleRay(o, d);
    StackEntry stack[kMaxBlasDepth + 1];
    int sp = 0;
    uint32_t cur = rec.blasRoot, curCount = 0;
    for (;;) {
      bool descended = false;
      if (curCount > 0) {
        for (uint32_t i = cur; i < cur + curCount; ++i) {
          count(counters_ ? &counters_->triangles : nullptr);
          float t, b1, b2;
          const BvhTriangle& tri = a_.blasRecords[i].triangle;
          if (intersectTriangle(triRay, tri, ray_.tMin, best_.t, t, b1, b2) &&
              beats(t, instance, tri.primitive, best_) &&
              (!alphaTested || a_.alpha.accepts(rec.mesh, tri.primitive, b1, b2, ray_, instance))) {
            best_ = {t, instance, tri.primitive, b1, b2};
            if constexpr (AnyHit) return true;
          }
        }
      } else {
        count(counters_ ? &counters_->nodes : nullptr);
        const BlasNode& node = a_.blasRecords[cur].node;
        descended = visitWide(node, [&](uint32_t slot) { return blasChildRecord(node, slot); }, boxRay, stack, sp, cur,
                              curCount);
      }
      if (descended) continue;
      if (!pop(stack, sp, cur, curCount)) return false;
    }
  }

  const SceneAccel& a_;
  const Ray& ray_;
  uint32_t mask_;
  TraceCounters* counters_;
  Hit best_;
};

}  // namespace

Hit traceClosest(const SceneAccel& accel, const Ray& ray, uint32_t rayMask, TraceCounters* counters) {
  return Traversal<false>(accel, ray, rayMask, counters).run();
}

bool traceAny(const SceneAccel& accel, const Ray& ray, uint32_t rayMask, TraceCounters* counters) {
  return Traversal<true>(accel, ray, rayMask, counters).run().hit();
}

BruteForceTracer::BruteForceTracer(const SceneAccel& accel) : accel_(accel) {
  for (const InstanceRecord& rec : accel.instances) {
    Box box{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
    for (const BvhTriangle& t : accel.blas[rec.mesh].triangles) {
      for (const float* v : {t.v0, t.v1, t.v2}) {
        for (int r = 0; r < 3; ++r) {
          const double w = double(rec.objectToWorld[r][0]) * v[0] + double(rec.objectToWorld[r][1]) * v[1] +
                           double(rec.objectToWorld[r][2]) * v[2] + double(rec.objectToWorld[r][3]);
          box.lo[r] = std::min(box.lo[r], w);
          box.hi[r] = std::max(box.hi[r], w);
        }
      }
    }
    // Padding far above float rounding of the transform, so no hit is culled.
    double size = 0;
    for (int r = 0; r < 3; ++r) size = std::max(size, box.hi[r] - box.lo[r]);
    for (int r = 0; r < 3; ++r) {
      box.lo[r] -= 1e-3 * size + 1e-6;
      box.hi[r] += 1e-3 * size + 1e-6;
    }
    instanceBounds_.push_back(box);
  }
}

Hit BruteForceTracer::traceClosest(const Ray& ray, uint32_t rayMask) const {
  Hit best;
  best.t = ray.tMax;
  for (uint32_t instance = 0; instance < accel_.instances.size(); ++instance) {
    const InstanceRecord& rec = accel_.instances[instance];
    if ((rec.mask & rayMask & 0xFFu) == 0) continue;
    const Box& box = instanceBounds_[instance];
    double tNear = ray.tMin, tFar = std::isinf(ray.tMax) ? 1e300 : double(ray.tMax);
    for (int a = 0; a < 3 && tNear <= tFar; ++a) {
      const double o = ray.origin[a], d = ray.direction[a];
      if (d == 0) {
        if (o < box.lo[a] || o > box.hi[a]) tNear = 1e300;
        continue;
      }
      double t0 = (box.lo[a] - o) / d, t1 = (box.hi[a] - o) / d;
      if (t0 > t1) std::swap(t0, t1);
      tNear = std::max(tNear, t0);
      tFar = std::min(tFar, t1);
    }
    if (tNear > tFar) continue;
    Vec3 o, d;
    toObjectSpace(rec.worldToObject, ray, o, d);
    const TriangleRay triRay = prepareTriangleRay(o, d);
    for (const BvhTriangle& tri : accel_.blas[rec.mesh].triangles) {
      float t, b1, b2;
      if (intersectTriangle(triRay, tri, ray.tMin, best.t, t, b1, b2) && beats(t, instance, tri.primitive, best) &&
          ((rec.mask & kInstanceAlphaTested) == 0 || accel_.alpha.accepts(rec.mesh, tri.primitive, b1, b2, ray, instance)))
        best = {t, instance, tri.primitive, b1, b2};
    }
  }
  return best;
}

}  // namespace rtwave::cpu
