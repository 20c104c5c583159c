// GPU benchmark of the wavefront pipeline: per-pass times from timestamp queries (median and spread
// over frames after a warm-up) and rays per second, for the standing scenes; the many-instance
// claim as a ratio measured in this run (TRACE of cubes:16 over cubes:8).
//
//   ./build/bench/rtwave-wavefront-bench [--size WxH] [--frames N] [--adapter cpu|gpu|NAME]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "programs/builtin_programs.h"
#include "rtwave/rtwave.h"
#include "gpu/strings.h"
#include "trace/frame_timing.h"

using namespace rtwave;

int main(int argc, char** argv) {
  uint32_t width = 640, height = 360, frames = 10;
  std::string adapter;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--size") std::sscanf(v.c_str(), "%ux%u", &width, &height);
    else if (a == "--frames") frames = uint32_t(std::max(1, std::atoi(v.c_str())));
    else if (a == "--adapter") adapter = v;
  }
  try {
    gpu::DeviceOptions options;
    options.adapter = adapter;
    gpu::Device device = gpu::Device::create(options);
    std::printf("# rtwave wavefront benchmark\n\nadapter: %s (%s), %ux%u, %u frames after 2 warm-up frames\n\n",
                device.adapterInfo().name().c_str(), std::string(gpu::backendName(device.adapterInfo().backend)).c_str(),
                width, height, frames);
    std::printf("| scene | program | instances | triangles | TLAS build | GENERATE | TRACE (all rounds) | SHADE (all rounds) | RESOLVE | total ms (min..max) | rays/frame | Mrays/s (TRACE) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    double trace8 = 0, trace16 = 0;
    for (auto [sceneName, programName] : {std::pair{"cubes:8", "stress"}, std::pair{"cubes:16", "stress"}, std::pair{"atrium", "sponza"}}) {
      const Scene scene = loadScene(sceneName);
      const SceneAccel accel = buildSceneAccel(scene);
      GpuScene gpuScene(device, scene, accel);
      const BuiltinProgram builtin = *findBuiltinProgram(programName);
      WavefrontProgram program(device, {std::string(builtin.source), builtin.name + ".wgsl", builtin.maxDepth, true});
      Renderer renderer(device, program, gpuScene, {width, height});
      const FrameTimings t = measureFrames(renderer, scene.camera, 2, frames);
      const double trace = medianOf(t, "TRACE");
      if (std::string(sceneName) == "cubes:8") trace8 = trace;
      if (std::string(sceneName) == "cubes:16") trace16 = trace;
      const uint64_t rays = t.rays.traced;
      std::printf("| %s | %s | %zu | %zu | %.0f us | %.0f us | %.0f us | %.0f us | %.0f us | %.2f (%.2f..%.2f) | %llu | %.2f |\n", sceneName,
                  programName, scene.instances.size(), scene.instancedTriangleCount(), medianOf(t, "TLAS"),
                  medianOf(t, "GENERATE"), trace, medianOf(t, "SHADE"), medianOf(t, "RESOLVE"), t.total.medianUs / 1000,
                  t.total.minUs / 1000, t.total.maxUs / 1000, (unsigned long long)rays, trace > 0 ? rays / trace : 0.0);
    }
    if (trace8 > 0) std::printf("\nTRACE cubes:16 / cubes:8 = %.2fx (8x the instances; target <= 1.2x)\n", trace16 / trace8);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "rtwave-wavefront-bench: %s\n", e.what());
    return 1;
  }
}
