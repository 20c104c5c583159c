// What the path-tracer tests share: a sphere under an environment, rendering with the built-in
// pathtracer program, and the pixels that see the sphere.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "gpu/test_device.h"
#include "programs/builtin_programs.h"
#include "rtwave/rtwave.h"
#include "scene/mesh_builder.h"

namespace rtwave::test {

inline constexpr float kPi = 3.14159265358979f;

// One material's sphere of radius 1 at the origin (`segments` around, half as many rings), smooth
// normals, under `environment`, no sun.
inline Scene sphereScene(const Material& material, const Environment& environment, int segments = 96) {
  Scene scene;
  scene.name = "sphere";
  MeshBuilder b("sphere");
  b.surface(segments, segments / 2, [](float u, float v) {
    const float theta = kPi * v, phi = 2 * kPi * u;
    return Vec3{std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
  }, 0);
  Mesh mesh = b.take();
  // The seam's and poles' duplicated vertices get the exact sphere normal: it is the position.
  mesh.normals = mesh.positions;
  scene.meshes.push_back(std::move(mesh));
  scene.materials.push_back(material);
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.environment = environment;
  scene.sun.enabled = false;
  scene.camera = {{0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 40.0f};
  return scene;
}

struct Rendered {
  uint32_t width, height;
  std::vector<float> rgba;
  Vec3 at(uint32_t x, uint32_t y) const {
    const float* p = &rgba[(size_t(y) * width + x) * 4];
    return {p[0], p[1], p[2]};
  }
  Vec3 mean() const {
    double sum[3] = {0, 0, 0};
    for (size_t i = 0; i < size_t(width) * height; ++i)
      for (int k = 0; k < 3; ++k) sum[k] += rgba[i * 4 + size_t(k)];
    const double n = double(width) * height;
    return {float(sum[0] / n), float(sum[1] / n), float(sum[2] / n)};
  }
};

// A scene on the test device and the pathtracer compiled at `maxDepth` (0: the program's own): what
// the tests that drive a Renderer themselves share. Not movable (the GPU scene points at the device).
struct PathTracerRig {
  gpu::Device device;
  SceneAccel accel;
  GpuScene gpuScene;
  WavefrontProgram program;
  explicit PathTracerRig(const Scene& scene, uint32_t maxDepth = 0)
      : device(makeTestDevice()),
        accel(buildSceneAccel(scene)),
        gpuScene(device, scene, accel),
        program(device, ProgramDesc{std::string(findBuiltinProgram("pathtracer")->source), "pathtracer.wgsl", maxDepth}) {}
  PathTracerRig(const PathTracerRig&) = delete;
  PathTracerRig& operator=(const PathTracerRig&) = delete;
};

// `maxDepth` 0: the program's own.
inline Rendered renderPathTraced(const Scene& scene, uint32_t width, uint32_t height, uint32_t spp, uint32_t maxDepth = 0,
                                 Sampler sampler = Sampler::Sobol, float fireflyClamp = 0) {
  PathTracerRig rig(scene, maxDepth);
  RenderTargetDesc target{width, height};
  target.sampler = sampler;
  target.fireflyClamp = fireflyClamp;
  Renderer renderer(rig.device, rig.program, rig.gpuScene, target);
  for (uint32_t s = 0; s < spp; ++s) renderer.renderFrame(scene.camera);
  Rendered out{width, height, renderer.readImage()};
  rig.device.throwIfError();
  return out;
}

// Where the centre ray of pixel (x, y) passes the unit sphere at the origin: its distance from the
// centre and, when it hits (miss < 1), the sphere's normal there and the direction back to the eye.
struct PixelOnSphere {
  float miss;
  Vec3 normal, toEye;
};

inline PixelOnSphere pixelOnUnitSphere(const Camera& camera, uint32_t x, uint32_t y, uint32_t width, uint32_t height) {
  const Ray ray = primaryRay(camera, x, y, width, height);
  const Vec3 d = normalize(ray.direction), oc = -ray.origin;
  const float along = dot(oc, d), miss = length(oc - d * along);
  const Vec3 n = miss < 1 ? normalize(ray.origin + d * (along - std::sqrt(1 - miss * miss))) : Vec3{0, 0, 0};
  return {miss, n, -d};
}

// Mean of the pixels whose centre ray meets the unit sphere well inside its outline, and of those
// that miss it by a margin.
struct SphereMeans {
  Vec3 inside, outside;
  float maxInside = 0;  // largest channel of any inside pixel
};

inline SphereMeans sphereMeans(const Rendered& r, const Camera& camera) {
  double in[3] = {0, 0, 0}, out[3] = {0, 0, 0};
  size_t nIn = 0, nOut = 0;
  SphereMeans m;
  for (uint32_t y = 0; y < r.height; ++y)
    for (uint32_t x = 0; x < r.width; ++x) {
      const float miss = pixelOnUnitSphere(camera, x, y, r.width, r.height).miss;
      const Vec3 c = r.at(x, y);
      if (miss < 0.9f) {
        for (int k = 0; k < 3; ++k) in[k] += (&c.x)[k];
        m.maxInside = std::max({m.maxInside, c.x, c.y, c.z});
        ++nIn;
      } else if (miss > 1.1f) {
        for (int k = 0; k < 3; ++k) out[k] += (&c.x)[k];
        ++nOut;
      }
    }
  m.inside = Vec3{float(in[0] / nIn), float(in[1] / nIn), float(in[2] / nIn)};
  m.outside = Vec3{float(out[0] / nOut), float(out[1] / nOut), float(out[2] / nOut)};
  return m;
}

inline void expectNear(Vec3 got, Vec3 want, float relative, const std::string& what) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR((&got.x)[k], (&want.x)[k], relative * (&want.x)[k]) << what << " channel " << k;
}


}  // namespace rtwave::test
