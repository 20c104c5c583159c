// GPU traversal (ray query) == CPU reference on 100k random rays per scene, closest hit and shadow
// (any-hit) mode; ordered == unordered traversal.
#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "cpu/reference_tracer.h"
#include "rtwave/gpu/buffer.h"
#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "gpu/test_device.h"
#include "rtwave_trace_tests_wgsl.h"
#include "support/alpha_scene.h"
#include "support/random_rays.h"
#include "support/scenes.h"
#include "rtwave/trace/ray_query.h"

namespace rtwave {
namespace {

struct GpuRay {
  float origin[3], tMin, direction[3], tMax;
};
struct GpuHit {
  float t;
  uint32_t instance, primitive;
  float b1, b2;
};
static_assert(sizeof(GpuHit) == 20);

constexpr float kFar = 3.0e38f;  // RT_FAR

class GpuTracer {
 public:
  GpuTracer(const gpu::Device& device, const Scene& scene, const SceneAccel& accel, bool ordered = true)
      : device_(device), gpuScene_(device, scene, accel) {
    const gpu::BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform},
                                     {1, WGPUBufferBindingType_ReadOnlyStorage},
                                     {2, WGPUBufferBindingType_Storage}};
    layout_ = gpu::createBindGroupLayout(device, slots, "trace test");
    RayQueryOptions options;
    options.orderedTraversal = ordered;
    program_ = std::make_unique<RayQueryProgram>(device, test_wgsl::trace_rays, "trace_rays.wgsl", layout_.get(), options);
    gpu::CommandEncoder encoder(device, "tlas");
    gpuScene_.recordTlasBuild(encoder.get());
    device.submit(encoder.finish());
  }

  std::vector<GpuHit> trace(const std::vector<Ray>& rays, bool anyHit) {
    using namespace gpu;
    std::vector<GpuRay> in(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
      std::memcpy(in[i].origin, &rays[i].origin, 12);
      std::memcpy(in[i].direction, &rays[i].direction, 12);
      in[i].tMin = rays[i].tMin;
      in[i].tMax = std::min(rays[i].tMax, kFar);
    }
    Buffer params = Buffer::create(device_, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "params");
    Buffer rayBuf = Buffer::create(device_, in.size() * sizeof(GpuRay), WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst, "rays");
    Buffer hitBuf = Buffer::create(device_, in.size() * sizeof(GpuHit),
                                   WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "hits");
    const std::array<uint32_t, 4> p{uint32_t(rays.size()), anyHit ? 1u : 0u, 0, 0};
    uploadArray<uint32_t>(device_, params, p);
    uploadArray<GpuRay>(device_, rayBuf, in);
    fillWords(device_, hitBuf, 0xDEADBEEFu);  // poison: an unwritten hit reads as instance 0xDEADBEEF
    const BufferBinding bindings[] = {{0, params.get()}, {1, rayBuf.get()}, {2, hitBuf.get()}};
    BindGroupHandle group = createBindGroup(device_, layout_.get(), bindings, "trace test");
    const uint32_t groups = groupsFor(rays.size(), 64);
    const uint32_t gx = std::min(groups, device_.limits().maxComputeWorkgroupsPerDimension);
    CommandEncoder encoder(device_, "trace");
    program_->dispatch(encoder.get(), gpuScene_, group.get(), gx, groupsFor(groups, gx));
    device_.submit(encoder.finish());
    return readArray<GpuHit>(device_, hitBuf, rays.size());
  }

 private:
  const gpu::Device& device_;
  GpuScene gpuScene_;
  gpu::BindGroupLayoutHandle layout_;
  std::unique_ptr<RayQueryProgram> program_;
};

float minBarycentric(float b1, float b2) { return std::min({1.0f - b1 - b2, b1, b2}); }

class GpuTraceVsReference : public ::testing::TestWithParam<std::string> {};

// Closest hits: the same instance and primitive for >= 99.99% of rays, and t within 1e-5 relative
// (WGSL allows 2.5-ulp division and may fuse multiply-adds). Every disagreement is printed and must be
// a ray within rounding of a triangle edge (a barycentric below 1e-4 on either side) or a tie (both
// distances within 1e-5).
TEST_P(GpuTraceVsReference, ClosestHitAndShadowModeOnHundredThousandRays) {
  gpu::Device device = test::makeTestDevice();
  const Scene scene = loadScene(GetParam());
  const SceneAccel accel = buildSceneAccel(scene);
  GpuTracer tracer(device, scene, accel);
  const std::vector<Ray> rays = test::randomRays(scene, 100000, 2024);
  const std::vector<GpuHit> closest = tracer.trace(rays, false);
  const std::vector<GpuHit> any = tracer.trace(rays, true);

  size_t same = 0, explained = 0, unexplained = 0, anyWrong = 0;
  double worstT = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const cpu::Hit want = cpu::traceClosest(accel, rays[i]);
    const GpuHit& got = closest[i];
    const bool wantHit = want.hit(), gotHit = got.instance != cpu::kNoHit;
    if (wantHit == gotHit && (!wantHit || (got.instance == want.instance && got.primitive == want.primitive))) {
      ++same;
      if (wantHit) {
        const double rel = std::abs(double(got.t) - want.t) / std::max(1e-6, double(want.t));
        worstT = std::max(worstT, rel);
        EXPECT_LE(rel, 1e-5) << "ray " << i << ": t " << got.t << " vs " << want.t;
      }
    } else {
      const bool nearEdge = (wantHit && minBarycentric(want.b1, want.b2) < 1e-4f) ||
                            (gotHit && got.instance < accel.instances.size() && minBarycentric(got.b1, got.b2) < 1e-4f);
      const bool tie = wantHit && gotHit && std::abs(double(got.t) - want.t) <= 1e-5 * std::max(1e-6, double(want.t));
      (nearEdge || tie ? explained : unexplained)++;
      std::cout << "ray " << i << (nearEdge ? " (near an edge)" : tie ? " (tie)" : " (UNEXPLAINED)") << ": GPU instance "
                << got.instance << " primitive " << got.primitive << " t " << got.t << ", CPU instance " << want.instance
                << " primitive " << want.primitive << " t " << want.t << "\n";
    }
    const bool wantAny = cpu::traceAny(accel, rays[i]);
    const bool gotAny = any[i].instance != cpu::kNoHit;
    if (gotAny != wantAny) {
      ++anyWrong;
      std::cout << "shadow ray " << i << ": GPU " << gotAny << ", CPU " << wantAny << "\n";
    }
  }
  std::cout << test::shortName(GetParam()) << ": " << same << " identical, " << explained << " explained, "
            << unexplained << " unexplained; worst relative t difference " << worstT << "\n";
  EXPECT_EQ(unexplained, 0u);
  EXPECT_GE(double(same) / rays.size(), 0.9999);
  EXPECT_LE(anyWrong, rays.size() / 10000) << "shadow rays differing from the CPU";
  device.throwIfError();
}

INSTANTIATE_TEST_SUITE_P(Scenes, GpuTraceVsReference,
                         ::testing::Values(std::string("triangle"), std::string("cubes:8"), std::string("atrium"),
                                           test::kCylinderEngine.string()), test::SceneParamName());

TEST(GpuTraversal, OrderedAndUnorderedGiveTheSameHits) {
  gpu::Device device = test::makeTestDevice();
  const Scene scene = loadScene("atrium");
  const SceneAccel accel = buildSceneAccel(scene);
  GpuTracer ordered(device, scene, accel, true), unordered(device, scene, accel, false);
  const std::vector<Ray> rays = test::randomRays(scene, 20000, 77);
  const auto a = ordered.trace(rays, false), b = unordered.trace(rays, false);
  size_t differ = 0;
  for (size_t i = 0; i < rays.size(); ++i)
    if (a[i].instance != b[i].instance || a[i].primitive != b[i].primitive || a[i].t != b[i].t) {
      if (++differ <= 10)
        std::cout << "ray " << i << ": ordered (" << a[i].instance << ", " << a[i].primitive << ", " << a[i].t
                  << ") unordered (" << b[i].instance << ", " << b[i].primitive << ", " << b[i].t << ")\n";
    }
  // Both find the closest hit with the same arithmetic and tie rule; only re-culling of ties could differ.
  EXPECT_LE(differ, rays.size() / 10000);
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

// Alpha-tested cards: the GPU's TRACE and the CPU reference apply the same coverage rule. A ray may
// differ only where the coverage it met lies within rounding (1e-3) of its cutoff or threshold, or
// near a triangle edge; and alpha must matter (many rays pass through cut-out parts of the cards).
TEST(GpuAlphaTest, MaskAndBlendAgreeWithTheReference) {
  gpu::Device device = test::makeTestDevice();
  const Scene scene = test::alphaCardsScene();
  const SceneAccel accel = buildSceneAccel(scene);
  Scene opaque = scene;
  for (Material& m : opaque.materials) m.alphaMode = AlphaMode::Opaque;
  const SceneAccel opaqueAccel = buildSceneAccel(opaque);
  GpuTracer tracer(device, scene, accel);
  const std::vector<Ray> rays = test::randomRays(scene, 100000, 77);
  const std::vector<GpuHit> closest = tracer.trace(rays, false);
  const std::vector<GpuHit> any = tracer.trace(rays, true);
  auto nearThreshold = [&](uint32_t instance, uint32_t primitive, float b1, float b2, const Ray& ray) {
    if (instance >= accel.instances.size()) return false;
    const auto c = accel.alpha.coverage(accel.instances[instance].mesh, primitive, b1, b2, ray, instance);
    return c && std::abs(c->alpha - c->threshold) < 1e-3f;
  };
  size_t same = 0, explained = 0, unexplained = 0, cutAway = 0, anyWrong = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const cpu::Hit want = cpu::traceClosest(accel, rays[i]);
    const GpuHit& got = closest[i];
    if (cpu::traceClosest(opaqueAccel, rays[i]).instance != want.instance) ++cutAway;
    if (got.instance == want.instance && (!want.hit() || got.primitive == want.primitive)) {
      ++same;
    } else {
      // The nearer of the two hits was rejected by one side and accepted by the other.
      const bool explainedHere = nearThreshold(want.instance, want.primitive, want.b1, want.b2, rays[i]) ||
                                 nearThreshold(got.instance, got.primitive, got.b1, got.b2, rays[i]) ||
                                 (want.hit() && minBarycentric(want.b1, want.b2) < 1e-4f) ||
                                 (got.instance < accel.instances.size() && minBarycentric(got.b1, got.b2) < 1e-4f);
      (explainedHere ? explained : unexplained)++;
      if (!explainedHere)
        std::cout << "ray " << i << ": GPU instance " << got.instance << " primitive " << got.primitive << " t " << got.t
                  << ", CPU instance " << want.instance << " primitive " << want.primitive << " t " << want.t << "\n";
    }
    if ((any[i].instance != cpu::kNoHit) != cpu::traceAny(accel, rays[i])) ++anyWrong;
  }
  std::cout << same << " identical, " << explained << " within rounding of a cutoff or an edge, " << unexplained
            << " unexplained; " << cutAway << " rays see something else than with opaque cards\n";
  EXPECT_EQ(unexplained, 0u);
  EXPECT_GE(double(same) / rays.size(), 0.999);
  EXPECT_LE(anyWrong, rays.size() / 1000) << "shadow rays differing from the CPU";
  EXPECT_GE(cutAway, rays.size() / 50) << "the cards' alpha must change what rays hit";
  device.throwIfError();
}

}  // namespace
}  // namespace rtwave
