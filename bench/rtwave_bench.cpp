// rtwave's benchmark suite: every claim measured side by side in one process.
//   1. rtwave TRACE vs Embree 3 on the same primary and shadow rays (read back from the GPU), with a
//      check that both find the same hits;
//   2. megakernel vs wavefront frame times for the same programs;
//   2b. path tracing (atrium, depth 8): the multi-bounce workload, wavefront vs megakernel;
//   3. scaling: TRACE against instances, triangles and resolution; TLAS build against instances;
//      BLAS build against triangles;
//   3b. the two TLAS builders (PLOC, LBVH): build time and TRACE time on the trees they make;
//   3c. ray state at 1920x1080 with the default bound and without, and the frame time of each;
//   4. per-ray work (BVH nodes and triangles visited, from the CPU twin of the same traversal);
//   5. motion: the atrium's deformation, refit and TLAS build as a share of a path-traced frame, and
//      the refit against a CPU rebuild of the same meshes;
//   6. convergence (convergence.cpp): image error at equal samples for the samplers, the light tree
//      and the denoiser, against references rendered in the same run.
// Figures are medians over frames after a warm-up, with min..max; every comparison is a ratio of two
// figures measured in this run. Writes OUT/results.md, OUT/results.json and, where gnuplot is
// installed, OUT/*.png.
//
//   ./build/bench/rtwave-bench [--out DIR] [--frames N] [--quick] [--only SECTION] [--adapter cpu|gpu|NAME]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "convergence.h"
#include "cpu/reference_tracer.h"
#include "cpu_timing.h"
#include "embree_tracer.h"
#include "gpu/strings.h"
#include "programs/builtin_programs.h"
#include "rtwave/rtwave.h"
#include "scene/mesh_utils.h"
#include "trace/frame_timing.h"

using namespace rtwave;
using nlohmann::json;

namespace {

struct Options {
  std::string out = "bench-results";
  uint32_t frames = 7;
  uint32_t warmup = 2;
  bool quick = false;
  std::string adapter;
  std::string only;  // one section: embree, megakernel, pathtracing, scaling, tlas, raystate, work, motion or convergence
};

using bench::measureCpu;
using bench::Stat;

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

std::string spread(const PassStat& p, double scale = 1e-3) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.2f (%.2f..%.2f)", p.medianUs * scale, p.minUs * scale, p.maxUs * scale);
  return buf;
}

// Sums of the named passes' per-frame medians, as a PassStat (min/max summed too: a bound, not a sample).
PassStat passSum(const FrameTimings& t, const std::string& prefix) {
  PassStat s{prefix, 0, 0, 0};
  for (const PassStat& p : t.passes)
    if (p.name.rfind(prefix, 0) == 0) {
      s.medianUs += p.medianUs;
      s.minUs += p.minUs;
      s.maxUs += p.maxUs;
    }
  return s;
}

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

PassStat statOf(const std::vector<double>& v) {
  if (v.empty()) return {};
  return PassStat{"", medianOf(v), *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end())};
}

struct Session {
  gpu::Device device;
  Options options;
  std::ostringstream md;
  json results;
};

struct Prepared {
  Scene scene;
  SceneAccel accel;
  std::unique_ptr<GpuScene> gpuScene;
};

Prepared prepare(const gpu::Device& device, const std::string& sceneName, TlasBuilder tlas = TlasBuilder::Ploc) {
  Prepared p{loadScene(sceneName), {}, nullptr};
  p.accel = buildSceneAccel(p.scene, {}, tlas);
  p.gpuScene = std::make_unique<GpuScene>(device, p.scene, p.accel);
  return p;
}

// cubes:N shrunk to the extent of cubes:8 (positions and cube sizes scaled by 8/N) and seen from
// cubes:8's camera: the view and the screen it covers stay the same while the instances grow.
Scene fixedViewCubes(int n) {
  Scene scene = loadScene("cubes:" + std::to_string(n));
  const float f = 8.0f / float(n);
  for (Instance& i : scene.instances) i.objectToWorld = Mat3x4::scale({f, f, f}) * i.objectToWorld;
  scene.camera = loadScene("cubes:8").camera;
  return scene;
}

Prepared prepareFixedViewCubes(const gpu::Device& device, int n, TlasBuilder tlas = TlasBuilder::Ploc) {
  Prepared p{fixedViewCubes(n), {}, nullptr};
  p.accel = buildSceneAccel(p.scene, {}, tlas);
  p.gpuScene = std::make_unique<GpuScene>(device, p.scene, p.accel);
  return p;
}

FrameTimings timeFrames(Session& s, Prepared& p, const std::string& programName, uint32_t width, uint32_t height,
                        ExecutionMode mode = ExecutionMode::Wavefront, Renderer** keep = nullptr,
                        std::unique_ptr<Renderer>* owner = nullptr, std::unique_ptr<WavefrontProgram>* programOwner = nullptr,
                        uint64_t maxRayStateBytes = kDefaultRayStateBytes) {
  const BuiltinProgram b = *findBuiltinProgram(programName);
  auto program = std::make_unique<WavefrontProgram>(s.device, ProgramDesc{std::string(b.source), b.name + ".wgsl", 0, true, mode});
  auto renderer = std::make_unique<Renderer>(s.device, *program, *p.gpuScene, RenderTargetDesc{width, height, 2, 0, maxRayStateBytes});
  FrameTimings t = measureFrames(*renderer, p.scene.camera, s.options.warmup, s.options.frames);
  if (keep != nullptr) {
    *keep = renderer.get();
    *owner = std::move(renderer);
    *programOwner = std::move(program);
  }
  return t;
}

// 1. rtwave TRACE vs Embree on the atrium's primary and shadow rays. rtwave frames and Embree runs
// alternate (one frame, then Embree on its primary and its shadow rays, ...), so that the load of a
// shared machine drifting during the run falls on both alike; the ratios are the medians of the
// per-pair ratios.
void embreeComparison(Session& s) {
  const uint32_t w = 640, h = 360;
  Prepared p = prepare(s.device, "atrium");
  Renderer* renderer = nullptr;
  std::unique_ptr<Renderer> owner;
  std::unique_ptr<WavefrontProgram> program;
  const FrameTimings t = timeFrames(s, p, "stress", w, h, ExecutionMode::Wavefront, &renderer, &owner, &program);
  const std::vector<Ray> primary = renderer->readRays(0, uint32_t(t.rays.primary), Renderer::RayKind::Path);
  const std::vector<Ray> shadow = renderer->readRays(1, uint32_t(t.rays.shadow), Renderer::RayKind::Shadow);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  const bench::EmbreeTracer embree(p.scene);
  std::vector<cpu::Hit> eh = embree.intersect(primary, threads);  // warm-up
  std::vector<char> eo = embree.occluded(shadow, threads);
  std::vector<double> tracePrimaryUs, traceShadowUs, embreePrimaryUs, embreeShadowUs, ratioPrimary, ratioShadow;
  // Three pairs per --frames: one pair's ratio moves by 2x on a shared host, and a pair costs little.
  for (uint32_t pair = 0; pair < 3 * std::max(s.options.frames, 1u); ++pair) {
    const FrameTimings frame = measureFrames(*renderer, p.scene.camera, 0, 1);
    tracePrimaryUs.push_back(passSum(frame, "TRACE 0").medianUs);
    traceShadowUs.push_back(std::max(1.0, passSum(frame, "TRACE 1").medianUs));
    embreePrimaryUs.push_back(1e6 * bench::timeOnce([&] { eh = embree.intersect(primary, threads); }));
    embreeShadowUs.push_back(1e6 * bench::timeOnce([&] { eo = embree.occluded(shadow, threads); }));
    // rtwave's rays per second over Embree's, for the same rays: Embree's time over rtwave's.
    ratioPrimary.push_back(embreePrimaryUs.back() / tracePrimaryUs.back());
    ratioShadow.push_back(embreeShadowUs.back() / traceShadowUs.back());
  }
  // Agreement: Embree against rtwave's hits (the CPU reference, which the GPU matches ray for ray).
  // A tie: both hit, at distances within 1e-4 relative: coincident or touching surfaces, where
  // either answer is right.
  size_t same = 0, ties = 0, occludedSame = 0;
  for (size_t i = 0; i < primary.size(); ++i) {
    const cpu::Hit r = cpu::traceClosest(p.accel, primary[i]);
    if (r.instance == eh[i].instance && r.primitive == eh[i].primitive) ++same;
    else if (r.hit() && eh[i].hit() && std::abs(double(r.t) - eh[i].t) <= 1e-4 * std::max(1e-3, double(r.t))) ++ties;
  }
  for (size_t i = 0; i < shadow.size(); ++i) occludedSame += (cpu::traceAny(p.accel, shadow[i]) == bool(eo[i])) ? 1 : 0;
  const PassStat tracePrimary = statOf(tracePrimaryUs), traceShadow = statOf(traceShadowUs);
  const PassStat embreePrimary = statOf(embreePrimaryUs), embreeShadow = statOf(embreeShadowUs);
  // Ratios, not times: the median of the pairs' ratios, and their range.
  const auto ratioText = [](const std::vector<double>& r) {
    return fmt("%.3f", medianOf(r)) + "x (" + fmt("%.3f", *std::min_element(r.begin(), r.end())) + ".." +
           fmt("%.3f", *std::max_element(r.begin(), r.end())) + ")";
  };
  const double gp = primary.size() / tracePrimary.medianUs, gs = shadow.size() / traceShadow.medianUs;
  const double ep = primary.size() / embreePrimary.medianUs, es = shadow.size() / embreeShadow.medianUs;
  s.md << "## rtwave TRACE vs Embree 3, atrium " << w << "x" << h << " (stress program: primary + shadow)\n\n"
       << "Embree: " << threads << " threads, two-level scene (one scene per mesh, instanced), high build quality. "
       << "The rays are the GPU's own, read back after a frame. " << ratioPrimary.size()
       << " pairs, each an rtwave frame and then Embree on the same primary and shadow rays; the ratio is the median "
          "of the pairs' ratios (their range in parentheses).\n\n"
       << "| rays | count | rtwave TRACE ms | rtwave Mrays/s | Embree ms | Embree Mrays/s | rtwave / Embree | same hits |\n"
       << "|---|---|---|---|---|---|---|---|\n"
       << "| primary (closest) | " << primary.size() << " | " << spread(tracePrimary) << " | " << fmt("%.2f", gp) << " | "
       << spread(embreePrimary) << " | " << fmt("%.2f", ep) << " | " << ratioText(ratioPrimary) << " | "
       << fmt("%.3f", 100.0 * same / primary.size()) << "% |\n"
       << "| shadow (any hit) | " << shadow.size() << " | " << spread(traceShadow) << " | " << fmt("%.2f", gs) << " | "
       << spread(embreeShadow) << " | " << fmt("%.2f", es) << " | " << ratioText(ratioShadow) << " | "
       << fmt("%.3f", 100.0 * occludedSame / std::max<size_t>(1, shadow.size())) << "% |\n\n"
       << "Of the primary rays with different hits, " << ties << " of " << (primary.size() - same)
       << " are ties (both tracers hit at distances within 1e-4 relative: coincident or touching faces, or a shared "
          "edge, where either triangle is right); same hit or tie: "
       << fmt("%.3f", 100.0 * (same + ties) / primary.size()) << "%.\n\n";
  s.results["embree"] = {{"primary_rays", primary.size()}, {"shadow_rays", shadow.size()}, {"rtwave_primary_mrays", gp},
                         {"rtwave_shadow_mrays", gs}, {"embree_primary_mrays", ep}, {"embree_shadow_mrays", es},
                         {"ratio_primary", medianOf(ratioPrimary)}, {"ratio_shadow", medianOf(ratioShadow)},
                         {"same_primary_hits", double(same) / primary.size()},
                         {"same_or_tied_primary_hits", double(same + ties) / primary.size()},
                         {"same_shadow_results", double(occludedSame) / std::max<size_t>(1, shadow.size())}};
}

// 2. Megakernel vs wavefront.
void megakernelComparison(Session& s) {
  s.md << "## Megakernel vs wavefront, 640x360 (frame time = sum of the frame's passes)\n\n"
       << "| scene | program | wavefront ms | megakernel ms | megakernel / wavefront |\n|---|---|---|---|---|\n";
  json rows = json::array();
  for (auto [scene, program] : {std::pair{"triangle", "triangle"}, std::pair{"cubes:8", "stress"}, std::pair{"cubes:16", "stress"},
                                std::pair{"atrium", "sponza"}}) {
    Prepared p = prepare(s.device, scene);
    const FrameTimings wave = timeFrames(s, p, program, 640, 360, ExecutionMode::Wavefront);
    const FrameTimings mega = timeFrames(s, p, program, 640, 360, ExecutionMode::Megakernel);
    s.md << "| " << scene << " | " << program << " | " << spread(wave.total) << " | " << spread(mega.total) << " | "
         << fmt("%.2f", mega.total.medianUs / wave.total.medianUs) << "x |\n";
    rows.push_back({{"scene", scene}, {"program", program}, {"wavefront_ms", wave.total.medianUs / 1e3},
                    {"megakernel_ms", mega.total.medianUs / 1e3}});
  }
  s.md << "\n";
  s.results["megakernel"] = rows;
}

// 2b. Path tracing: the multi-bounce workload the wavefront is for, on `scene`. The two modes' frames
// alternate (one wavefront frame, one megakernel frame, ...), so that the load of a shared machine
// drifting during the run falls on both alike; the speed-up is the median of the per-pair ratios.
void pathTracingAb(Session& s, const std::string& scene, const std::string& key) {
  const uint32_t w = 640, h = 360;
  Prepared p = prepare(s.device, scene);
  const BuiltinProgram b = *findBuiltinProgram("pathtracer");
  struct Mode {
    std::unique_ptr<WavefrontProgram> program;
    std::unique_ptr<Renderer> renderer;
    std::vector<double> totals, traces, shades;
    FrameTimings last;
  };
  Mode modes[2];
  for (int m = 0; m < 2; ++m) {
    const ExecutionMode mode = m == 0 ? ExecutionMode::Wavefront : ExecutionMode::Megakernel;
    // Depth 8, the A/B's reference depth (the program's own is 16).
    modes[m].program = std::make_unique<WavefrontProgram>(s.device, ProgramDesc{std::string(b.source), "pathtracer.wgsl", 8, true, mode});
    modes[m].renderer = std::make_unique<Renderer>(s.device, *modes[m].program, *p.gpuScene, RenderTargetDesc{w, h});
    measureFrames(*modes[m].renderer, p.scene.camera, s.options.warmup, 0);
  }
  std::vector<double> ratios;
  for (uint32_t f = 0; f < s.options.frames; ++f) {
    for (Mode& m : modes) {
      m.last = measureFrames(*m.renderer, p.scene.camera, 0, 1);
      m.totals.push_back(m.last.total.medianUs);
      m.traces.push_back(passSum(m.last, "TRACE").medianUs);
      m.shades.push_back(passSum(m.last, "SHADE").medianUs);
    }
    ratios.push_back(modes[1].totals.back() / modes[0].totals.back());
  }
  const FrameStats& rays = modes[0].last.rays;
  const double wave = medianOf(modes[0].totals), mega = medianOf(modes[1].totals), speedup = medianOf(ratios);
  auto mrays = [&](double us) { return double(rays.traced) / std::max(1.0, us); };
  s.md << "## Path tracing: " << scene << " " << w << "x" << h << ", pathtracer program, depth 8\n\n"
       << "Both modes trace the same rays (" << rays.traced << " per frame: " << rays.primary << " primary, " << rays.secondary
       << " bounce, " << rays.shadow << " shadow) and render the same image. Their frames alternate, one of each per pair.\n\n"
       << "| mode | ms per frame | Mrays/s | TRACE ms | SHADE ms |\n|---|---|---|---|---|\n"
       << "| wavefront | " << spread(statOf(modes[0].totals)) << " | " << fmt("%.2f", mrays(wave)) << " | " << spread(statOf(modes[0].traces))
       << " | " << spread(statOf(modes[0].shades)) << " |\n"
       << "| megakernel | " << spread(statOf(modes[1].totals)) << " | " << fmt("%.2f", mrays(mega)) << " | - | - |\n\n"
       << "Wavefront speed-up: **" << fmt("%.2f", speedup) << "x** (median over the pairs of megakernel frame time / wavefront "
       << "frame time; " << fmt("%.2f", *std::min_element(ratios.begin(), ratios.end())) << ".."
       << fmt("%.2f", *std::max_element(ratios.begin(), ratios.end())) << "x; goal >= 1.25x).\n\n";
  s.results[key] = {{"traced_rays", rays.traced}, {"wavefront_ms", wave / 1e3}, {"megakernel_ms", mega / 1e3},
                              {"wavefront_mrays", mrays(wave)}, {"megakernel_mrays", mrays(mega)},
                              {"trace_ms", medianOf(modes[0].traces) / 1e3}, {"shade_ms", medianOf(modes[0].shades) / 1e3},
                              {"speedup", speedup}};
}

// The atrium (mostly diffuse) and the materials scene (glass, clearcoat, sheen, iridescence,
// anisotropy and metal: where SHADE's divergence costs a megakernel most).
void pathTracing(Session& s) {
  pathTracingAb(s, "atrium", "pathtracing");
  pathTracingAb(s, "materials", "pathtracing_materials");
}

// 5. Motion (SPEC §9): the atrium animated, a new time every frame (1/24 s apart), path-traced at
// 640x360 and depth 8: DEFORM + BLAS refit + TLAS build as a share of the frame; and the GPU refit
// against building the same meshes' BLASes on the CPU at the same pose (one thread).
void motion(Session& s) {
  const uint32_t w = 640, h = 360;
  Prepared p = prepare(s.device, "atrium");
  const BuiltinProgram b = *findBuiltinProgram("pathtracer");
  WavefrontProgram program(s.device, ProgramDesc{std::string(b.source), "pathtracer.wgsl", 8, true, ExecutionMode::Wavefront});
  Renderer renderer(s.device, program, *p.gpuScene, RenderTargetDesc{w, h});
  const SceneAnimation& anim = p.scene.animation;
  uint32_t frame = 0;
  const FrameTimings t = measureFrames(renderer, p.scene.camera, s.options.warmup, s.options.frames, [&](uint32_t, bool) {
    p.gpuScene->setPose(p.scene, evaluatePose(anim, double(frame++) / 24.0));
    renderer.resetAccumulation();
  });
  const PassStat deform = passSum(t, "DEFORM"), refit = passSum(t, "BLAS refit"), tlas = passSum(t, "TLAS build");
  const double motionUs = deform.medianUs + refit.medianUs + tlas.medianUs, share = motionUs / std::max(1.0, t.total.medianUs);
  // The CPU rebuild of every deforming mesh at a pose mid-animation, the best of three.
  Scene posed = p.scene;
  poseScene(posed, 2.5);
  size_t triangles = 0, vertices = 0;
  double rebuildUs = 1e30;
  for (int run = 0; run < 3; ++run) {
    const auto start = std::chrono::steady_clock::now();
    size_t nodes = 0;  // kept, so that the builds are not optimised away
    for (const MeshDeformation& d : anim.deformations) {
      nodes += buildBlas(posed.meshes[d.mesh]).nodes.size();
      if (run == 0) triangles += posed.meshes[d.mesh].triangleCount(), vertices += d.restPositions.size();
    }
    if (nodes == 0) std::cerr << "rtwave-bench: motion: the deforming meshes built no nodes\n";
    rebuildUs = std::min(rebuildUs, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() * 1e6);
  }
  const double refitRatio = refit.medianUs / std::max(1.0, rebuildUs);
  s.md << "## Motion: atrium " << w << "x" << h << ", pathtracer depth 8, a new pose every frame\n\n"
       << anim.deformations.size() << " deforming meshes (" << vertices << " vertices, " << triangles << " triangles: 10 banners "
       << "with two morph targets each, 12 skinned plants); the other " << p.scene.meshTriangleCount() - triangles
       << " unique triangles are static and pay nothing.\n\n"
       << "| pass | ms per frame |\n|---|---|\n| DEFORM | " << spread(deform) << " |\n| BLAS refit | " << spread(refit) << " |\n"
       << "| TLAS build | " << spread(tlas) << " |\n| whole frame | " << spread(t.total) << " |\n\n"
       << "DEFORM + refit + TLAS build: **" << fmt("%.1f", 100 * share) << "%** of the frame (goal <= 10%). "
       << "Refit " << fmt("%.3f", refit.medianUs / 1e3) << " ms against a CPU rebuild of the same meshes (binned SAH, one thread) of "
       << fmt("%.2f", rebuildUs / 1e3) << " ms: **1/" << fmt("%.0f", 1 / std::max(1e-9, refitRatio)) << "** (goal <= 1/20).\n\n";
  s.results["motion"] = {{"deform_ms", deform.medianUs / 1e3}, {"refit_ms", refit.medianUs / 1e3}, {"tlas_ms", tlas.medianUs / 1e3},
                         {"frame_ms", t.total.medianUs / 1e3}, {"share", share}, {"cpu_rebuild_ms", rebuildUs / 1e3},
                         {"refit_over_rebuild", refitRatio}, {"deformed_triangles", triangles}};
}

struct Curve {
  std::string name, xLabel, yLabel;
  std::vector<std::pair<double, double>> points;
};

void writePlot(const Session& s, const Curve& c, const std::string& file) {
  const std::filesystem::path dir(s.options.out);
  const std::string data = (dir / (file + ".dat")).string();
  std::ofstream out(data);
  for (auto [x, y] : c.points) out << x << " " << y << "\n";
  out.close();
  std::ofstream gp((dir / (file + ".gp")).string());
  gp << "set terminal pngcairo size 720,420 noenhanced\nset output '" << (dir / (file + ".png")).string() << "'\n"
     << "set title '" << c.name << "'\nset xlabel '" << c.xLabel << "'\nset ylabel '" << c.yLabel << "'\n"
     << "set grid\nset logscale x\nset key off\nplot '" << data << "' using 1:2 with linespoints lw 2 pt 7\n";
  gp.close();
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0)
    std::system(("gnuplot '" + (dir / (file + ".gp")).string() + "'").c_str());
}

// 3. Scaling curves.
void scaling(Session& s) {
  const bool quick = s.options.quick;
  json scalingJson;
  // TRACE and TLAS build against instances.
  {
    Curve trace{"TRACE (primary + shadow) vs instances, cubes:N, 640x360", "instances", "TRACE ms"};
    Curve tlas{"TLAS build vs instances", "instances", "TLAS build ms"};
    s.md << "## Scaling\n\n### Against instances (cubes:N, stress, 640x360)\n\n"
         << "| N | instances | TLAS build ms | TRACE ms (all rounds) | TRACE vs 512 instances |\n|---|---|---|---|---|\n";
    double base = 0;
    for (int n : quick ? std::vector<int>{8, 16} : std::vector<int>{8, 12, 16, 24, 32, 40}) {
      Prepared p = prepare(s.device, "cubes:" + std::to_string(n));
      const FrameTimings t = timeFrames(s, p, "stress", 640, 360);
      const PassStat tr = passSum(t, "TRACE"), tb = passSum(t, "TLAS");
      if (base == 0) base = tr.medianUs;
      s.md << "| " << n << " | " << n * n * n << " | " << spread(tb) << " | " << spread(tr) << " | "
           << fmt("%.2f", tr.medianUs / base) << "x |\n";
      trace.points.push_back({double(n * n * n), tr.medianUs / 1e3});
      tlas.points.push_back({double(n * n * n), tb.medianUs / 1e3});
    }
    writePlot(s, trace, "trace_vs_instances");
    writePlot(s, tlas, "tlas_vs_instances");
    s.md << "\n![TRACE vs instances](trace_vs_instances.png)\n![TLAS build vs instances](tlas_vs_instances.png)\n\n";
    scalingJson["instances"] = trace.points;
    scalingJson["tlas"] = tlas.points;
  }
  // The same against instances with the view held still (issue 11's measure): above, the camera
  // backs away as the grid grows, so rays see fewer, smaller cubes.
  {
    Curve trace{"TRACE (primary + shadow) vs instances, fixed view, 640x360", "instances", "TRACE ms"};
    s.md << "### Against instances at a fixed view (cubes:N shrunk to cubes:8's extent, cubes:8's camera)\n\n"
         << "| N | instances | TRACE ms (all rounds) | rays traced | TRACE vs 512 instances |\n|---|---|---|---|---|\n";
    double base = 0;
    for (int n : quick ? std::vector<int>{8, 16} : std::vector<int>{8, 16, 24, 32, 40}) {
      Prepared p = prepareFixedViewCubes(s.device, n);
      const FrameTimings t = timeFrames(s, p, "stress", 640, 360);
      const PassStat tr = passSum(t, "TRACE");
      if (base == 0) base = tr.medianUs;
      s.md << "| " << n << " | " << n * n * n << " | " << spread(tr) << " | " << t.rays.traced << " | "
           << fmt("%.2f", tr.medianUs / base) << "x |\n";
      trace.points.push_back({double(n * n * n), tr.medianUs / 1e3});
    }
    writePlot(s, trace, "trace_vs_instances_fixed_view");
    s.md << "\n![TRACE vs instances, fixed view](trace_vs_instances_fixed_view.png)\n\n";
    scalingJson["instances_fixed_view"] = trace.points;
  }
  // TRACE against triangles: copies of the atrium (its instances repeated side by side).
  {
    Curve c{"TRACE (primary rays) vs triangles, atrium:K copies, 640x360", "triangles", "TRACE ms"};
    s.md << "### Against triangles (atrium:K, primary rays only, 640x360)\n\n"
         << "| copies | instances | triangles | TRACE ms | vs 1 copy |\n|---|---|---|---|---|\n";
    double base = 0;
    for (int k : quick ? std::vector<int>{1, 4} : std::vector<int>{1, 4, 16}) {
      Prepared p = prepare(s.device, "atrium:" + std::to_string(k));
      const FrameTimings t = timeFrames(s, p, "triangle", 640, 360);
      const PassStat tr = passSum(t, "TRACE");
      if (base == 0) base = tr.medianUs;
      s.md << "| " << k << " | " << p.scene.instances.size() << " | " << p.scene.instancedTriangleCount() << " | " << spread(tr)
           << " | " << fmt("%.2f", tr.medianUs / base) << "x |\n";
      c.points.push_back({double(p.scene.instancedTriangleCount()), tr.medianUs / 1e3});
    }
    writePlot(s, c, "trace_vs_triangles");
    s.md << "\n![TRACE vs triangles](trace_vs_triangles.png)\n\n";
    scalingJson["triangles"] = c.points;
  }
  // TRACE against resolution.
  {
    Curve c{"TRACE (primary rays) vs pixels, atrium", "pixels", "TRACE ms"};
    s.md << "### Against resolution (atrium, primary rays only)\n\n| size | rays | TRACE ms | Mrays/s |\n|---|---|---|---|\n";
    Prepared p = prepare(s.device, "atrium");
    for (auto [w, h] : quick ? std::vector<std::pair<uint32_t, uint32_t>>{{320, 180}, {640, 360}}
                             : std::vector<std::pair<uint32_t, uint32_t>>{{320, 180}, {640, 360}, {1280, 720}, {1920, 1080}}) {
      const FrameTimings t = timeFrames(s, p, "triangle", w, h);
      const PassStat tr = passSum(t, "TRACE");
      s.md << "| " << w << "x" << h << " | " << t.rays.traced << " | " << spread(tr) << " | "
           << fmt("%.2f", t.rays.traced / tr.medianUs) << " |\n";
      c.points.push_back({double(w) * h, tr.medianUs / 1e3});
    }
    writePlot(s, c, "trace_vs_resolution");
    s.md << "\n![TRACE vs resolution](trace_vs_resolution.png)\n\n";
    scalingJson["resolution"] = c.points;
  }
  // BLAS build against triangles (one core, the flattened atrium copies as one mesh).
  {
    Curve c{"BLAS build (binned SAH, one core) vs triangles", "triangles", "build s"};
    s.md << "### BLAS build against triangles (flattened atrium:K, one core)\n\n"
         << "With spatial splits (the default) and without. The curve is the default's.\n\n"
         << "| triangles | spatial splits | build s (median, min..max) | Mtri/s | SAH cost | triangle records |\n"
         << "|---|---|---|---|---|---|\n";
    for (int k : quick ? std::vector<int>{1} : std::vector<int>{1, 2, 4}) {
      const Scene flat = flattenInstances(loadScene("atrium:" + std::to_string(k)));
      const size_t n = flat.meshes[0].triangleCount();
      for (const bool spatial : {true, false}) {
        BlasBuildSettings settings;
        settings.spatialSplits = spatial;
        Blas blas;
        const Stat st = measureCpu(3, [&] { blas = buildBlas(flat.meshes[0], settings); });
        s.md << "| " << n << " | " << (spatial ? "yes" : "no") << " | " << fmt("%.3f", st.median) << " (" << fmt("%.3f", st.min)
             << ".." << fmt("%.3f", st.max) << ") | " << fmt("%.2f", n / st.median / 1e6) << " | " << fmt("%.1f", blas.sahCost)
             << " | " << blas.triangles.size() << " |\n";
        if (spatial) c.points.push_back({double(n), st.median});
      }
    }
    writePlot(s, c, "blas_vs_triangles");
    s.md << "\n![BLAS build vs triangles](blas_vs_triangles.png)\n\n";
    scalingJson["blas"] = c.points;
  }
  s.results["scaling"] = scalingJson;
}

// 3b. The two GPU TLAS builders side by side: build time and the TRACE time of the tree they make.
void tlasBuilders(Session& s) {
  struct Case {
    std::string label;
    std::function<Prepared(TlasBuilder)> make;
  };
  const std::vector<Case> cases = {
      {"atrium (888 instances)", [&](TlasBuilder b) { return prepare(s.device, "atrium", b); }},
      {"cubes:8 (512)", [&](TlasBuilder b) { return prepare(s.device, "cubes:8", b); }},
      {"cubes:20 (8000)", [&](TlasBuilder b) { return prepare(s.device, "cubes:20", b); }},
      {"cubes:40 (64000), cubes:8's view", [&](TlasBuilder b) { return prepareFixedViewCubes(s.device, 40, b); }},
  };
  s.md << "## TLAS builders: PLOC (default) vs the Morton sweep tree (LBVH), stress program, 640x360\n\n"
       << "| scene | builder | TLAS build ms | TRACE ms (all rounds) | TLAS height | PLOC rounds | TRACE LBVH / PLOC |\n"
       << "|---|---|---|---|---|---|---|\n";
  json rows = json::array();
  for (const Case& c : cases) {
    double trace[2] = {0, 0};
    for (TlasBuilder b : {TlasBuilder::Ploc, TlasBuilder::Lbvh}) {
      Prepared p = c.make(b);
      const FrameTimings t = timeFrames(s, p, "stress", 640, 360);
      const PassStat tr = passSum(t, "TRACE"), tb = passSum(t, "TLAS");
      trace[int(b)] = tr.medianUs;
      s.md << "| " << c.label << " | " << tlasBuilderName(b) << " | " << spread(tb) << " | " << spread(tr) << " | "
           << p.accel.tlas.height << " | " << (b == TlasBuilder::Ploc ? std::to_string(p.accel.tlas.plocRounds) : "-") << " | "
           << (b == TlasBuilder::Lbvh ? fmt("%.2f", trace[1] / trace[0]) + "x" : "") << " |\n";
      rows.push_back({{"scene", c.label}, {"builder", tlasBuilderName(b)}, {"tlas_build_ms", tb.medianUs / 1e3},
                      {"trace_ms", tr.medianUs / 1e3}, {"height", p.accel.tlas.height},
                      {"ploc_rounds", p.accel.tlas.plocRounds}});
    }
  }
  s.md << "\n";
  s.results["tlas_builders"] = rows;
}

// 3c. Ray state at 1920x1080: what each built-in program keeps with the default bound and without one
// (the bindings' limit alone), and what the bound's extra tiles cost a frame (stress, primary + shadow).
void rayState(Session& s) {
  const uint32_t w = 1920, h = 1080;
  Prepared p = prepare(s.device, "atrium");
  s.md << "## Ray state at 1920x1080 (atrium; ray records of " << kRayStateBytes
       << " B and payloads in A and B, sort orders 8 B; 2 slots per pixel)\n\n"
       << "| program | payload B | bound | ray state MB | tiles | frame ms (stress: all passes) | TRACE ms |\n|---|---|---|---|---|---|---|\n";
  json rows = json::array();
  for (const char* name : {"stress", "sponza", "pathtracer"}) {
    const BuiltinProgram b = *findBuiltinProgram(name);
    WavefrontProgram program(s.device, ProgramDesc{std::string(b.source), b.name + ".wgsl", 0, true});
    for (uint64_t bound : {kDefaultRayStateBytes, uint64_t{0}}) {
      const Renderer r(s.device, program, *p.gpuScene, {w, h, 2, 0, bound});
      const std::string boundText = bound ? fmt("%.0f MB", double(bound) / 1e6) : "none (bindings)";
      std::string frameMs = "-", traceMs = "-";
      json row = {{"program", name}, {"payload_bytes", program.payloadStride()}, {"bound_bytes", bound},
                  {"ray_state_bytes", r.rayStateBytes()}, {"tiles", r.tileCount()}};
      if (std::string(name) == "stress") {  // the others take ~15 s a frame at 1080p on lavapipe
        const FrameTimings t = timeFrames(s, p, name, w, h, ExecutionMode::Wavefront, nullptr, nullptr, nullptr, bound);
        frameMs = spread(t.total);
        traceMs = spread(passSum(t, "TRACE"));
        row["frame_ms"] = t.total.medianUs / 1e3;
      }
      s.md << "| " << name << " | " << program.payloadStride() << " | " << boundText << " | "
           << fmt("%.1f", double(r.rayStateBytes()) / 1e6) << " | " << r.tileCount() << " | " << frameMs << " | " << traceMs
           << " |\n";
      rows.push_back(row);
    }
  }
  s.md << "\n";
  s.results["ray_state"] = rows;
}

// 4. Per-ray work of the same traversal (the CPU twin visits exactly what the GPU does).
void workCounters(Session& s) {
  s.md << "## Per-ray work (640x360; the CPU twin of the GPU traversal, identical hits)\n\n"
       << "Primary rays, and a shadow ray (any hit) towards the sun from each primary hit, starting 1e-3 along it.\n\n"
       << "| scene | TLAS | nodes / ray | of which TLAS | instances / ray | triangles / ray | bytes / ray (TLAS nodes x 64 + BLAS nodes x 48 + triangles x 48) "
          "| shadow: nodes / ray | shadow: triangles / ray |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
  json rows = json::array();
  // "cubes:40 fixed": the 64000 instances of the fixed-view scaling table, in cubes:8's view.
  for (auto [name, builder] : {std::pair{"cubes:8", TlasBuilder::Ploc}, std::pair{"cubes:16", TlasBuilder::Ploc},
                               std::pair{"cubes:40 fixed", TlasBuilder::Ploc}, std::pair{"cubes:40 fixed", TlasBuilder::Lbvh},
                               std::pair{"atrium", TlasBuilder::Ploc}, std::pair{"atrium", TlasBuilder::Lbvh}}) {
    const Scene scene = std::string(name) == "cubes:40 fixed" ? fixedViewCubes(40) : loadScene(name);
    const SceneAccel accel = buildSceneAccel(scene, {}, builder);
    cpu::TraceCounters c, shadow;
    const Vec3 toSun = normalize(scene.sun.direction);
    uint64_t shadowRays = 0;
    const uint32_t w = 640, h = 360;
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const Ray ray = primaryRay(scene.camera, x, y, w, h);
        const cpu::Hit hit = cpu::traceClosest(accel, ray, 0xFF, &c);
        if (!hit.hit()) continue;
        Ray toward;
        toward.origin = ray.origin + ray.direction * hit.t + toSun * 1e-3f;
        toward.direction = toSun;
        cpu::traceAny(accel, toward, 0xFF, &shadow);
        ++shadowRays;
      }
    const double rays = double(w) * h, nodes = c.nodes / rays, tris = c.triangles / rays;
    const double tlasNodes = c.tlasNodes / rays, instances = c.instances / rays;
    const double sRays = double(std::max<uint64_t>(shadowRays, 1)), sNodes = shadow.nodes / sRays, sTris = shadow.triangles / sRays;
    const double bytes = tlasNodes * sizeof(BvhWideNode) + (nodes - tlasNodes) * sizeof(BlasNode) + tris * sizeof(BvhTriangle);
    s.md << "| " << name << " | " << tlasBuilderName(builder) << " | " << fmt("%.1f", nodes) << " | " << fmt("%.1f", tlasNodes) << " | " << fmt("%.1f", instances) << " | "
         << fmt("%.1f", tris) << " | " << fmt("%.0f", bytes) << " | " << fmt("%.1f", sNodes) << " | " << fmt("%.1f", sTris) << " |\n";
    rows.push_back({{"scene", name}, {"tlas", tlasBuilderName(builder)}, {"nodes_per_ray", nodes}, {"tlas_nodes_per_ray", tlasNodes},
                    {"instances_per_ray", instances}, {"triangles_per_ray", tris}, {"bytes_per_ray", bytes}, {"shadow_rays", shadowRays},
                    {"shadow_nodes_per_ray", sNodes}, {"shadow_triangles_per_ray", sTris}});
  }
  s.md << "\n";
  s.results["work"] = rows;
}

std::string cpuName() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") o.quick = true;
    else if (a == "--out" && i + 1 < argc) o.out = argv[++i];
    else if (a == "--frames" && i + 1 < argc) o.frames = uint32_t(std::max(1, std::atoi(argv[++i])));
    else if (a == "--adapter" && i + 1 < argc) o.adapter = argv[++i];
    else if (a == "--only" && i + 1 < argc) o.only = argv[++i];
    else {
      std::fprintf(stderr, "rtwave-bench: unknown option %s (see the comment at the top of bench/rtwave_bench.cpp)\n", a.c_str());
      return 2;
    }
  }
  if (o.quick) o.frames = std::min<uint32_t>(o.frames, 3);
  try {
    gpu::DeviceOptions dopt;
    dopt.adapter = o.adapter;
    Session s{gpu::Device::create(dopt), o, {}, {}};
    std::filesystem::create_directories(o.out);
    const auto& a = s.device.adapterInfo();
    const std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    s.md << "# rtwave benchmarks\n\n- adapter: " << a.name() << " (" << gpu::backendName(a.backend) << ", "
         << gpu::adapterTypeName(a.type) << ")\n- CPU: " << cpuName() << ", " << std::thread::hardware_concurrency()
         << " threads\n- date: " << date << "\n- command: `" << command << "`\n- " << o.frames << " frames after " << o.warmup
         << " warm-up frames per figure; GPU times from timestamp queries\n\n";
    s.results["adapter"] = a.name();
    s.results["cpu"] = cpuName();
    s.results["date"] = date;
    s.results["command"] = command;
    using Section = void (*)(Session&);
    const std::pair<const char*, Section> sections[] = {
        {"embree", embreeComparison}, {"megakernel", megakernelComparison}, {"pathtracing", pathTracing},
        {"scaling", scaling}, {"tlas", tlasBuilders}, {"raystate", rayState}, {"work", workCounters}, {"motion", motion},
        {"convergence", [](Session& s) { bench::convergence(s.device, s.options.quick, s.md, s.results); }}};
    for (auto [title, section] : sections) {
      if (!o.only.empty() && o.only != title) continue;
      std::cerr << "rtwave-bench: " << title << "...\n";
      section(s);
    }
    std::ofstream(std::filesystem::path(o.out) / "results.md") << s.md.str();
    std::ofstream(std::filesystem::path(o.out) / "results.json") << s.results.dump(2) << "\n";
    std::cout << s.md.str();
    std::cerr << "rtwave-bench: wrote " << o.out << "/results.md, results.json and plots\n";
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "rtwave-bench: %s\n", e.what());
    return 1;
  }
}
