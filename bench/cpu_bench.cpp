// CPU-side benchmarks: BLAS build speed and quality, and CPU reference traversal speed.
// Every figure is the median of several runs after a warm-up, with the spread (min..max), and every
// comparison is a ratio of two figures measured in this process.
//
//   ./build/bench/rtwave-cpu-bench [--runs N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "rtwave/accel/scene_accel.h"
#include "cpu_timing.h"
#include "cpu/reference_tracer.h"
#include "rtwave/loaders.h"
#include "scene/mesh_utils.h"

using namespace rtwave;

namespace {

using bench::measureCpu;
using bench::Stat;

void blasBuild(int runs) {
  std::printf("## BLAS build (one core): the flattened scene as one mesh\n\n");
  std::printf("| scene | triangles | bins | build s (median, min..max) | Mtri/s | SAH cost | time vs 16 bins | SAH vs 16 bins |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const char* name : {"atrium", "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"}) {
    const Scene flat = flattenInstances(loadScene(name));
    const Mesh& mesh = flat.meshes[0];
    double baseTime = 0, baseSah = 0;
    for (uint32_t bins : {16u, 8u, 32u}) {
      BlasBuildSettings settings;
      settings.bins = bins;
      Blas blas;
      const Stat s = measureCpu(runs, [&] { blas = buildBlas(mesh, settings); });
      if (bins == 16) {
        baseTime = s.median;
        baseSah = blas.sahCost;
      }
      const std::string shortName = std::strrchr(name, '/') ? std::strrchr(name, '/') + 1 : name;
      std::printf("| %s | %zu | %u | %.4f (%.4f..%.4f) | %.2f | %.2f | %.2fx | %.3fx |\n", shortName.c_str(),
                  mesh.triangleCount(), bins, s.median, s.min, s.max, mesh.triangleCount() / s.median / 1e6,
                  blas.sahCost, s.median / baseTime, blas.sahCost / baseSah);
    }
  }
  std::printf("\n");
}

void traversal(int runs) {
  const uint32_t width = 640, height = 360;
  std::printf("## CPU reference traversal: primary rays of the default camera, %ux%u, closest hit\n\n", width, height);
  std::printf("| scene | form | threads | s per frame (median, min..max) | Mrays/s | vs two-level, 1 thread |\n");
  std::printf("|---|---|---|---|---|---|\n");
  const Scene scene = loadScene("atrium");
  const Scene flat = flattenInstances(scene);
  const SceneAccel twoLevel = buildSceneAccel(scene), oneMesh = buildSceneAccel(flat);
  std::vector<Ray> rays;
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) rays.push_back(primaryRay(scene.camera, x, y, width, height));
  double base = 0;
  for (auto [accelOf, form] : {std::pair{&twoLevel, "two-level (instances)"}, std::pair{&oneMesh, "one mesh"}}) {
    const SceneAccel* accel = accelOf;  // clang 14 cannot capture a structured binding
    for (unsigned threads : {1u, 2u}) {
      std::vector<cpu::Hit> hits(rays.size());
      const Stat s = measureCpu(runs, [&] {
        std::vector<std::thread> pool;
        for (unsigned t = 0; t < threads; ++t)
          pool.emplace_back([&, t] {
            for (size_t i = t; i < rays.size(); i += threads) hits[i] = cpu::traceClosest(*accel, rays[i]);
          });
        for (auto& th : pool) th.join();
      });
      if (base == 0) base = s.median;
      std::printf("| atrium | %s | %u | %.4f (%.4f..%.4f) | %.2f | %.2fx |\n", form, threads, s.median, s.min, s.max,
                  rays.size() / s.median / 1e6, base / s.median);
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
  std::printf("# rtwave CPU benchmarks (%d runs each after a warm-up; %u hardware threads)\n\n", runs,
              std::thread::hardware_concurrency());
  blasBuild(runs);
  traversal(runs);
  return 0;
}
