#include "embree_tracer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>

namespace rtwave::bench {

namespace {

template <typename F>
void parallelFor(size_t n, unsigned threads, F f) {
  std::vector<std::thread> pool;
  const size_t chunk = 256;
  std::atomic<size_t> next{0};
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (size_t begin; (begin = next.fetch_add(chunk)) < n;)
        for (size_t i = begin; i < std::min(n, begin + chunk); ++i) f(i);
    });
  for (auto& th : pool) th.join();
}

RTCRay toEmbree(const Ray& r) {
  RTCRay e{};
  e.org_x = r.origin.x;
  e.org_y = r.origin.y;
  e.org_z = r.origin.z;
  e.dir_x = r.direction.x;
  e.dir_y = r.direction.y;
  e.dir_z = r.direction.z;
  e.tnear = r.tMin;
  e.tfar = std::min(r.tMax, std::numeric_limits<float>::max());
  e.mask = 0xFFFFFFFFu;
  e.flags = 0;
  return e;
}

// The intersect context with what the alpha filter needs: the world-space ray (BLEND's threshold
// hashes it) and the coverage rule. Embree passes the context to filters unchanged.
struct AlphaContext {
  RTCIntersectContext base;
  const Ray* ray;
  const AlphaCoverage* alpha;
};

// Rejects candidate hits on alpha-tested triangles the coverage rule refuses (the geometry's user
// pointer is its mesh index).
void alphaFilter(const RTCFilterFunctionNArguments* args) {
  const auto* context = reinterpret_cast<const AlphaContext*>(args->context);
  const uint32_t mesh = uint32_t(reinterpret_cast<uintptr_t>(args->geometryUserPtr));
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const uint32_t primitive = RTCHitN_primID(args->hit, args->N, i);
    const uint32_t instance = RTCHitN_instID(args->hit, args->N, i, 0);
    const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
    if (!context->alpha->accepts(mesh, primitive, u, v, *context->ray, instance)) args->valid[i] = 0;
  }
}

}  // namespace

EmbreeTracer::EmbreeTracer(const Scene& scene) : alpha_(scene) {
  RTCDevice device = rtcNewDevice(nullptr);
  if (device == nullptr) throw std::runtime_error("Embree: rtcNewDevice failed");
  device_ = device;
  for (const Mesh& mesh : scene.meshes) {
    RTCScene s = rtcNewScene(device);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, mesh.positions.size()));
    std::memcpy(v, mesh.positions.data(), mesh.positions.size() * 12);
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, mesh.triangleCount()));
    std::memcpy(idx, mesh.indices.data(), mesh.indices.size() * 4);
    const uint32_t meshIndex = uint32_t(meshScenes_.size());
    if (alpha_.meshTested(meshIndex)) {
      rtcSetGeometryUserData(g, reinterpret_cast<void*>(uintptr_t(meshIndex)));
      rtcSetGeometryIntersectFilterFunction(g, alphaFilter);
      rtcSetGeometryOccludedFilterFunction(g, alphaFilter);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    rtcCommitScene(s);
    meshScenes_.push_back(s);
  }
  RTCScene top = rtcNewScene(device);
  for (uint32_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, static_cast<RTCScene>(meshScenes_[inst.mesh]));
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, inst.objectToWorld.m);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(top, g, i);  // geometry id = rtwave's instance index
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(top);
  top_ = top;
}

EmbreeTracer::~EmbreeTracer() {
  if (top_) rtcReleaseScene(static_cast<RTCScene>(top_));
  for (void* s : meshScenes_) rtcReleaseScene(static_cast<RTCScene>(s));
  if (device_) rtcReleaseDevice(static_cast<RTCDevice>(device_));
}

std::vector<cpu::Hit> EmbreeTracer::intersect(const std::vector<Ray>& rays, unsigned threads) const {
  std::vector<cpu::Hit> hits(rays.size());
  RTCScene top = static_cast<RTCScene>(top_);
  parallelFor(rays.size(), threads, [&](size_t i) {
    AlphaContext context{{}, &rays[i], &alpha_};
    rtcInitIntersectContext(&context.base);
    RTCRayHit rh{};
    rh.ray = toEmbree(rays[i]);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(top, &context.base, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
      hits[i] = {rh.ray.tfar, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v};
  });
  return hits;
}

std::vector<char> EmbreeTracer::occluded(const std::vector<Ray>& rays, unsigned threads) const {
  std::vector<char> out(rays.size(), 0);
  RTCScene top = static_cast<RTCScene>(top_);
  parallelFor(rays.size(), threads, [&](size_t i) {
    AlphaContext context{{}, &rays[i], &alpha_};
    rtcInitIntersectContext(&context.base);
    RTCRay r = toEmbree(rays[i]);
    rtcOccluded1(top, &context.base, &r);
    out[i] = r.tfar < 0 ? 1 : 0;  // Embree sets tfar to -inf for an occluded ray
  });
  return out;
}

}  // namespace rtwave::bench
