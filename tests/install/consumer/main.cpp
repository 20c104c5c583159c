// Through the installed public API only (<rtwave/rtwave.h>): renders the triangle scene with a program
// of its own and checks the image (the triangle's centre is its base colour, a corner the miss
// colour), then renders a glTF file (argv[2], when given) with the built-in path tracer into an
// sRGB-encoded PNG, as `rtwave render` does. Prints "consumer: ok" and exits 0, or says what differs
// and exits 1.
#include <rtwave/rtwave.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  const char* output = argc > 1 ? argv[1] : "consumer.png";
  const char* program = R"(struct Payload { unused: u32, }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0u)); }
fn closesthit(payload: Payload, hit: RtHit) { rtAccumulate(vec3f(0.25, 0.5, 0.75)); }
fn miss(payload: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(1.0, 0.0, 0.0)); }
)";
  try {
    rtwave::gpu::Device device = rtwave::gpu::Device::create();
    const rtwave::Scene scene = rtwave::loadScene("triangle");
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    rtwave::GpuScene gpuScene(device, scene, accel);
    const rtwave::WavefrontProgram prog(device, {program, "consumer.wgsl"});
    const uint32_t w = 64, h = 36;
    rtwave::Renderer renderer(device, prog, gpuScene, {w, h});
    renderer.renderFrame(scene.camera);
    const std::vector<float> rgba = renderer.readImage();
    rtwave::writePng(output, w, h, rtwave::toRgba8(rgba));
    auto at = [&](uint32_t x, uint32_t y, int c) { return rgba[(size_t(y) * w + x) * 4 + size_t(c)]; };
    const float centre[3] = {at(w / 2, h / 2, 0), at(w / 2, h / 2, 1), at(w / 2, h / 2, 2)};
    if (std::abs(centre[0] - 0.25f) > 1e-6f || std::abs(centre[1] - 0.5f) > 1e-6f || std::abs(centre[2] - 0.75f) > 1e-6f ||
        at(0, 0, 0) != 1.0f || at(0, 0, 1) != 0.0f) {
      std::printf("consumer: wrong image: centre %g %g %g, corner %g %g\n", centre[0], centre[1], centre[2], at(0, 0, 0), at(0, 0, 1));
      return 1;
    }
    if (argc > 3) {  // a glTF with the path tracer, a few lines as README shows them
      const rtwave::Scene model = rtwave::loadScene(argv[2]);
      const rtwave::SceneAccel modelAccel = rtwave::buildSceneAccel(model);
      rtwave::GpuScene modelGpu(device, model, modelAccel);
      const std::optional<rtwave::BuiltinProgram> pathtracer = rtwave::findBuiltinProgram("pathtracer");
      const rtwave::WavefrontProgram tracer(device, {std::string(pathtracer->source), "pathtracer.wgsl"});
      rtwave::Renderer r(device, tracer, modelGpu, {48, 32});
      for (int sample = 0; sample < 4; ++sample) r.renderFrame(model.camera);
      const std::vector<float> radiance = r.readImage();  // linear: the mean over samples
      rtwave::writePng(argv[3], 48, 32, rtwave::toDisplayRgba8(radiance, {rtwave::Tonemap::Agx, 0.0f}));
      double sum = 0;
      for (size_t i = 0; i < radiance.size(); i += 4) sum += radiance[i] + radiance[i + 1] + radiance[i + 2];
      if (!(sum > 0) || !std::isfinite(sum)) {
        std::printf("consumer: the path tracer's image of %s is black or not finite (sum %g)\n", argv[2], sum);
        return 1;
      }
    }
    std::printf("consumer: ok (%s, depth %u)\n", device.adapterInfo().name().c_str(), prog.maxDepth());
    return 0;
  } catch (const rtwave::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
