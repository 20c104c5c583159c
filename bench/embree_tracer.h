// The CPU baseline: Embree 3 (Debian's libembree-dev) over the same triangles and instance transforms
// as rtwave (a two-level scene: one Embree scene per mesh, instanced), tracing on every core. Meshes
// with alpha-tested materials get intersection filters that apply rtwave's coverage rule, so both
// tracers answer the same question.
#pragma once

#include <cstdint>
#include <vector>

#include "rtwave/accel/alpha_coverage.h"
#include "cpu/intersect.h"
#include "rtwave/scene.h"

namespace rtwave::bench {

class EmbreeTracer {
 public:
  explicit EmbreeTracer(const Scene& scene);
  ~EmbreeTracer();
  EmbreeTracer(const EmbreeTracer&) = delete;
  EmbreeTracer& operator=(const EmbreeTracer&) = delete;

  // Closest hits (instance, primitive, t) of `rays`, on `threads` threads.
  std::vector<cpu::Hit> intersect(const std::vector<Ray>& rays, unsigned threads) const;
  // Occlusion of `rays` (true: something lies in (tMin, tMax)).
  std::vector<char> occluded(const std::vector<Ray>& rays, unsigned threads) const;

 private:
  void* device_ = nullptr;            // RTCDevice
  void* top_ = nullptr;               // RTCScene
  std::vector<void*> meshScenes_;     // RTCScene per mesh
  AlphaCoverage alpha_;
};

}  // namespace rtwave::bench
