// The CPU reference tracer the tests trust: closest hit and any hit through TLAS -> BLAS, ordered
// nearest child first (descend the nearer child, push the farther only if hit, re-cull a popped node
// against the tightened closest distance), with the watertight triangle test of cpu/intersect.h.
#pragma once

#include "rtwave/accel/scene_accel.h"
#include "cpu/intersect.h"

namespace rtwave::cpu {

struct TraceCounters {
  uint64_t nodes = 0;      // BVH nodes fetched (TLAS + BLAS)
  uint64_t tlasNodes = 0;  // of which TLAS nodes
  uint64_t instances = 0;  // BLAS traversals begun (instances whose TLAS leaf was reached)
  uint64_t triangles = 0;  // triangle tests
};

// Hits count in (ray.tMin, ray.tMax]; hits on alpha-tested triangles count where accel.alpha accepts
// them (accel/alpha_coverage.h). Instances whose mask shares no bit with `rayMask` are skipped.
Hit traceClosest(const SceneAccel& accel, const Ray& ray, uint32_t rayMask = 0xFF, TraceCounters* counters = nullptr);
// Terminates at the first hit found (shadow rays): true when anything lies in (tMin, tMax).
bool traceAny(const SceneAccel& accel, const Ray& ray, uint32_t rayMask = 0xFF, TraceCounters* counters = nullptr);

// The ground truth for traceClosest, for tests only: every triangle of every instance whose world
// bounds the ray touches. Those bounds come from the transformed vertices in double precision, padded,
// and the box test is done in double: nothing of the BVH code or its rounding is involved.
class BruteForceTracer {
 public:
  explicit BruteForceTracer(const SceneAccel& accel);
  [[nodiscard]] Hit traceClosest(const Ray& ray, uint32_t rayMask = 0xFF) const;

 private:
  struct Box {
    double lo[3], hi[3];
  };
  const SceneAccel& accel_;
  std::vector<Box> instanceBounds_;
};

}  // namespace rtwave::cpu
