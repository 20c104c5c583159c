// stress: the many-instance benchmark. An N x N x N grid of cubes whose instances turn every frame,
// so the GPU rebuilds the TLAS every frame; prints each pass's GPU time once the frames are done.
//
//   ./build/examples/stress [N] [frames]     (defaults: 8, 20)
#include <cstdio>
#include <fstream>
#include <sstream>
#include <optional>
#include <string>

#include "common/example_args.h"
#include "rtwave/rtwave.h"

int main(int argc, char** argv) {
  const example::Args args(argc, argv,
                           "usage: stress [N] [FRAMES]\n"
                           "  Renders FRAMES frames (default: 20) of the cubes:N grid (N^3 instances, N from 1 to 64, default 8)\n"
                           "  at 640x360, every instance turning, and prints each pass's GPU time. Writes no file.\n",
                           2);
  const int n = args.number(0, 8, 1, 64, "N");
  const int frames = args.number(1, 20, 1, 100000, "FRAMES");
  try {
    std::ifstream file(EXAMPLE_DIR "/stress.wgsl");
    std::stringstream source;
    source << file.rdbuf();

    rtwave::gpu::Device device = rtwave::gpu::Device::create();
    const rtwave::Scene scene = rtwave::loadScene("cubes:" + std::to_string(n));
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    rtwave::GpuScene gpuScene(device, scene, accel);
    const rtwave::WavefrontProgram program(device, {source.str(), "stress.wgsl"});
    rtwave::Renderer renderer(device, program, gpuScene, {640, 360});

    std::optional<rtwave::gpu::PassTimings> last;
    for (int frame = 0; frame < frames; ++frame) {
      std::vector<rtwave::Instance> moved = scene.instances;
      for (rtwave::Instance& i : moved)  // every cube turns about the world's vertical axis
        i.objectToWorld = rtwave::Mat3x4::rotation({0, 1, 0}, 0.02f * float(frame)) * i.objectToWorld;
      gpuScene.setInstances(moved);
      renderer.resetAccumulation();
      renderer.renderFrame(scene.camera);
      if (auto t = renderer.timer().poll()) last = t;  // results arrive a frame or two late
    }
    if (auto t = renderer.timer().flush()) last = t;
    const rtwave::FrameStats stats = renderer.readStats();
    std::printf("cubes:%d, %zu instances, %d frames on %s\n", n, scene.instances.size(), frames,
                device.adapterInfo().name().c_str());
    if (last)
      for (size_t p = 0; p < last->microseconds.size(); ++p)
        std::printf("  %-12s %9.1f us\n", renderer.passNames()[p].c_str(), last->microseconds[p]);
    std::printf("  rays: %llu primary, %llu shadow\n", (unsigned long long)stats.primary, (unsigned long long)stats.shadow);
    return 0;
  } catch (const rtwave::Error& e) {
    std::fprintf(stderr, "stress: %s\n", e.what());
    return 1;
  }
}
