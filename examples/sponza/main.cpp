// sponza: renders the atrium (or any glTF/OBJ file) with sponza.wgsl — textures, two-sided shading,
// sun and shadow rays, one bounce, Reinhard + gamma — accumulating samples, and writes a PNG.
//
//   ./build/examples/sponza [scene or file] [samples] [out.png]     (defaults: atrium, 16, sponza.png)
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "common/example_args.h"
#include "rtwave/rtwave.h"

int main(int argc, char** argv) {
  const example::Args args(argc, argv,
                           "usage: sponza [SCENE] [SAMPLES] [OUT.png]\n"
                           "  Renders SCENE (default: atrium; or a .gltf/.glb/.obj file) at 960x540 with sponza.wgsl,\n"
                           "  SAMPLES samples per pixel (default: 16), and writes OUT.png (default: sponza.png, replaced).\n",
                           3);
  const std::string sceneName = args.text(0, "atrium");
  const int samples = args.number(1, 16, 1, 65536, "SAMPLES");
  const std::string output = args.output(2, "sponza.png", {".png"});
  try {
    std::ifstream file(EXAMPLE_DIR "/sponza.wgsl");
    std::stringstream source;
    source << file.rdbuf();

    rtwave::gpu::Device device = rtwave::gpu::Device::create();
    rtwave::LoadWarnings warnings;
    const rtwave::Scene scene = rtwave::loadScene(sceneName, &warnings);
    for (const std::string& w : warnings.messages) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    rtwave::GpuScene gpuScene(device, scene, accel);
    const rtwave::WavefrontProgram program(device, {source.str(), "sponza.wgsl"});
    const uint32_t width = 960, height = 540;
    rtwave::Renderer renderer(device, program, gpuScene, {width, height});
    for (int s = 0; s < samples; ++s) renderer.renderFrame(scene.camera);  // jittered, accumulated
    rtwave::writePng(output, width, height, rtwave::toRgba8(renderer.readImage()));
    std::printf("%s: %d samples, %zu triangles; wrote %s\n", sceneName.c_str(), samples, scene.instancedTriangleCount(),
                output.c_str());
    return 0;
  } catch (const rtwave::Error& e) {
    std::fprintf(stderr, "sponza: %s\n", e.what());
    return 1;
  }
}
