// hello_triangle: renders a scene with the program in hello_triangle.wgsl and writes a PNG.
//
//   ./build/examples/hello_triangle [scene] [out.png]     (defaults: triangle, hello_triangle.png)
#include <cstdio>
#include <fstream>
#include <sstream>

#include "rtwave/rtwave.h"

#ifndef HELLO_TRIANGLE_WGSL
#error "the build passes the path of hello_triangle.wgsl"
#endif

int main(int argc, char** argv) {
  const std::string sceneName = argc > 1 ? argv[1] : "triangle";
  const std::string output = argc > 2 ? argv[2] : "hello_triangle.png";
  try {
    std::ifstream file(HELLO_TRIANGLE_WGSL);
    std::stringstream source;
    source << file.rdbuf();

    rtwave::gpu::Device device = rtwave::gpu::Device::create();
    std::printf("adapter: %s\n", device.adapterInfo().name().c_str());
    const rtwave::Scene scene = rtwave::loadScene(sceneName);
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    rtwave::GpuScene gpuScene(device, scene, accel);
    const rtwave::WavefrontProgram program(device, {source.str(), "hello_triangle.wgsl", 1, true});
    rtwave::Renderer renderer(device, program, gpuScene, {640, 360});
    renderer.renderFrame(scene.camera);
    rtwave::writePng(output, 640, 360, rtwave::toRgba8(renderer.readImage()));
    std::printf("wrote %s\n", output.c_str());
    return 0;
  } catch (const rtwave::Error& e) {
    std::fprintf(stderr, "hello_triangle: %s\n", e.what());
    return 1;
  }
}
