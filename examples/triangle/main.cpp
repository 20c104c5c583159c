// triangle: the smallest complete rtwave program. Renders a scene with triangle.wgsl (flat base
// colour, one round) and writes a PNG; the image is bit-identical run to run.
//
//   ./build/examples/triangle [scene] [out.png]     (defaults: triangle, triangle.png)
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/example_args.h"
#include "rtwave/rtwave.h"

int main(int argc, char** argv) {
  const example::Args args(argc, argv,
                           "usage: triangle [SCENE] [OUT.png]\n"
                           "  Renders SCENE (default: triangle; or cubes:N, atrium, a .gltf/.glb/.obj file) at 640x360 with\n"
                           "  triangle.wgsl and writes OUT.png (default: triangle.png in the current folder, replaced).\n",
                           2);
  const std::string sceneName = args.text(0, "triangle");
  const std::string output = args.output(1, "triangle.png", {".png"});
  try {
    std::ifstream file(EXAMPLE_DIR "/triangle.wgsl");
    std::stringstream source;
    source << file.rdbuf();

    rtwave::gpu::Device device = rtwave::gpu::Device::create();
    const rtwave::Scene scene = rtwave::loadScene(sceneName);
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    rtwave::GpuScene gpuScene(device, scene, accel);
    const rtwave::WavefrontProgram program(device, {source.str(), "triangle.wgsl"});
    rtwave::Renderer renderer(device, program, gpuScene, {640, 360});
    renderer.renderFrame(scene.camera);
    // The triangle program has no resolve stage: its pixels are linear radiance, sRGB-encoded for the
    // PNG as `rtwave render` does (programs with a resolve write display values: toRgba8).
    rtwave::writePng(output, 640, 360, rtwave::toDisplayRgba8(renderer.readImage(), {}));
    std::printf("%s on %s: wrote %s\n", sceneName.c_str(), device.adapterInfo().name().c_str(), output.c_str());
    return 0;
  } catch (const rtwave::Error& e) {
    std::fprintf(stderr, "triangle: %s\n", e.what());
    return 1;
  }
}
