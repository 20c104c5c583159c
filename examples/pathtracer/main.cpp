// pathtracer: renders the atrium (or any glTF/OBJ file) with pathtracer.wgsl, accumulating samples,
// and writes linear radiance (.exr, .pfm) or a tone-mapped, sRGB-encoded PNG.
//
//   ./build/examples/pathtracer [scene or file] [samples] [out.png|out.exr|out.pfm]
//                                               (defaults: atrium, 64, pathtracer.png)
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "common/example_args.h"
#include "rtwave/rtwave.h"

int main(int argc, char** argv) {
  const example::Args args(argc, argv,
                           "usage: pathtracer [SCENE] [SAMPLES] [OUT.png|OUT.exr|OUT.pfm]\n"
                           "  Path-traces SCENE (default: atrium; or a .gltf/.glb/.obj file) at 640x360 with pathtracer.wgsl, SAMPLES\n"
                           "  samples per pixel (default: 64), and writes OUT (default: pathtracer.png, replaced): linear\n"
                           "  radiance in .exr/.pfm, sRGB in .png.\n",
                           3);
  const std::string sceneName = args.text(0, "atrium");
  const int samples = args.number(1, 64, 1, 65536, "SAMPLES");
  const std::string output = args.output(2, "pathtracer.png", {".png", ".exr", ".pfm"});
  try {
    std::ifstream file(EXAMPLE_DIR "/pathtracer.wgsl");
    std::stringstream source;
    source << file.rdbuf();

    rtwave::gpu::Device device = rtwave::gpu::Device::create();
    rtwave::LoadWarnings warnings;
    const rtwave::Scene scene = rtwave::loadScene(sceneName, &warnings);
    for (const std::string& w : warnings.messages) std::fprintf(stderr, "warning: %s\n", w.c_str());
    // A scene the device cannot hold is refused here, before the BVH build, saying what would fit.
    rtwave::requireSceneFits(scene, rtwave::measureSceneFootprint(scene), device.limits(), device.adapterInfo().name());
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    rtwave::GpuScene gpuScene(device, scene, accel);
    const rtwave::WavefrontProgram program(device, {source.str(), "pathtracer.wgsl"});
    const uint32_t width = 640, height = 360;
    rtwave::Renderer renderer(device, program, gpuScene, {width, height});
    for (int s = 0; s < samples; ++s) renderer.renderFrame(scene.camera);  // jittered, accumulated
    const std::vector<float> radiance = renderer.readImage();  // the mean over samples, linear
    if (output.ends_with(".exr")) rtwave::writeExr(output, width, height, radiance);
    else if (output.ends_with(".pfm")) rtwave::writePfm(output, width, height, radiance);
    else rtwave::writePng(output, width, height, rtwave::toDisplayRgba8(radiance, {rtwave::Tonemap::Agx, 0.0f}));
    std::printf("%s: %d samples, %zu triangles; wrote %s\n", sceneName.c_str(), samples, scene.instancedTriangleCount(),
                output.c_str());
    return 0;
  } catch (const rtwave::Error& e) {
    std::fprintf(stderr, "pathtracer: %s\n", e.what());
    return 1;
  }
}
