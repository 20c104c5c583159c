// rtwave's microfacet functions on the GPU (rt_microfacet.wgsl) against their CPU twins
// (src/materials/microfacet.cpp), and its table lookups against the CPU's: every function the path
// tracer's lobes are made of, at random inputs, outputs poisoned first.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "gpu/commands.h"
#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/trace/ray_query.h"
#include "gpu/test_device.h"
#include "materials/albedo_tables.h"
#include "materials/microfacet.h"
#include "rtwave/rtwave.h"
#include "rtwave_render_tests_wgsl.h"
#include "scene/mesh_builder.h"

namespace rtwave {
namespace {

struct Input {
  float alpha, cosine, eta, roughness, u[2], nl, pad;
};
struct Output {
  float ggxD, lambda, fresnel, sheenD, sheenV, ggxAlbedo, ggxSchlick, sheenAlbedo, glassAlbedo, anisotropicD, pad[2];
  float normal[3], pad2;
};
static_assert(sizeof(Input) == 32 && sizeof(Output) == 64);

void expectRelative(double got, double want, double tolerance, const std::string& what) {
  EXPECT_LE(std::abs(got - want), tolerance * std::max(1.0, std::abs(want))) << what << ": GPU " << got << ", CPU " << want;
}

TEST(MicrofacetGpu, EveryFunctionMatchesItsCpuTwin) {
  using namespace microfacet;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::vector<Input> inputs(256);
  for (Input& x : inputs) {
    x.roughness = u01(rng);
    x.alpha = ggxAlpha(x.roughness);
    x.cosine = 0.02f + 0.98f * u01(rng);
    x.eta = u01(rng) < 0.5f ? 1.05f + 1.9f * u01(rng) : 1 / (1.05f + 1.9f * u01(rng));
    x.u[0] = u01(rng);
    x.u[1] = u01(rng);
    x.nl = 0.05f + 0.95f * u01(rng);
  }
  gpu::Device device = test::makeTestDevice();
  Scene scene;  // ray queries need a scene: one triangle
  MeshBuilder b("triangle");
  b.triangle(b.vertex({0, 0, 0}, {}), b.vertex({1, 0, 0}, {}), b.vertex({0, 1, 0}, {}), 0);
  scene.meshes.push_back(b.take());
  scene.materials.push_back(Material{});
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  const SceneAccel accel = buildSceneAccel(scene);
  GpuScene gpuScene(device, scene, accel);
  const gpu::BufferSlot slots[] = {{0, WGPUBufferBindingType_ReadOnlyStorage}, {1, WGPUBufferBindingType_Storage}};
  gpu::BindGroupLayoutHandle layout = gpu::createBindGroupLayout(device, slots, "microfacet test");
  RayQueryProgram program(device, test_wgsl::microfacet_eval, "microfacet_eval.wgsl", layout.get());
  gpu::Buffer in = gpu::Buffer::create(device, inputs.size() * sizeof(Input), WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst, "in");
  gpu::Buffer out = gpu::Buffer::create(device, inputs.size() * sizeof(Output),
                                        WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "out");
  gpu::uploadArray<Input>(device, in, inputs);
  gpu::fillWords(device, out, 0x7FC00001u);  // poison: NaN everywhere an output is not written
  const gpu::BufferBinding bindings[] = {{0, in.get()}, {1, out.get()}};
  gpu::BindGroupHandle group = gpu::createBindGroup(device, layout.get(), bindings, "microfacet test");
  gpu::CommandEncoder encoder(device, "microfacet");
  program.dispatch(encoder.get(), gpuScene, group.get(), uint32_t(inputs.size() / 64));
  device.submit(encoder.finish());
  const std::vector<Output> got = gpu::readArray<Output>(device, out, inputs.size());
  device.throwIfError();

  for (size_t i = 0; i < inputs.size(); ++i) {
    const Input& x = inputs[i];
    const Output& o = got[i];
    const std::string at = "input " + std::to_string(i);
    expectRelative(o.ggxD, ggxD(x.alpha, x.cosine), 1e-4, at + " D");
    expectRelative(o.anisotropicD, ggxD(x.alpha, x.cosine), 1e-3, at + " anisotropic D at equal alphas");
    expectRelative(o.lambda, smithLambda(x.alpha, x.cosine), 1e-4, at + " Lambda");
    expectRelative(o.fresnel, dielectricFresnel(x.cosine, x.eta), 1e-4, at + " Fresnel");
    const float sheenAlpha = std::max(x.roughness * x.roughness, kMinSheenAlpha);
    expectRelative(o.sheenD, sheenD(sheenAlpha, x.cosine), 1e-3, at + " sheen D");
    expectRelative(o.sheenV, sheenVisibility(sheenAlpha, x.cosine, x.nl), 1e-3, at + " sheen V");
    const Vec3 m = sampleVisibleNormal(x.alpha, {std::sqrt(1 - x.cosine * x.cosine), 0, x.cosine}, x.u[0], x.u[1]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(o.normal[k], m[k], 2e-4) << at << " visible normal " << k;
    // The tables' lookups: the same entries, interpolated the same way.
    EXPECT_NEAR(o.ggxAlbedo, albedo::lookup2d(albedo::kGgx, x.cosine, x.roughness), 1e-5) << at << " GGX albedo";
    EXPECT_NEAR(o.ggxSchlick, 0.04f * albedo::lookup2d(albedo::kGgx, x.cosine, x.roughness) +
                                  0.96f * albedo::lookup2d(albedo::kGgxSchlick, x.cosine, x.roughness), 1e-5)
        << at << " GGX Schlick albedo";
    EXPECT_NEAR(o.sheenAlbedo, albedo::lookup2d(albedo::kSheen, x.cosine, x.roughness), 1e-5) << at << " sheen albedo";
    EXPECT_NEAR(o.glassAlbedo, albedo::lookupGlass(x.cosine, x.roughness, x.eta), 1e-5) << at << " glass albedo";
  }
}

}  // namespace
}  // namespace rtwave
