#include "convergence.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "programs/aov_renderer.h"
#include "programs/builtin_programs.h"
#include "rtwave/rtwave.h"
#include "scene/mesh_builder.h"

namespace rtwave::bench {

namespace {

constexpr uint32_t kWidth = 128, kHeight = 72;
constexpr double kEpsilon = 1e-2;                // relMSE's guard for dark pixels: (x - r)^2 / (r^2 + eps)
constexpr uint32_t kReferenceFirst = 1u << 24;  // the references' sample indices: disjoint from every image's

using Image = std::vector<float>;  // RGBA per pixel

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

struct Case {
  std::string name;
  Scene scene;
  SceneAccel accel;
  std::unique_ptr<GpuScene> gpu;
};

std::unique_ptr<Case> upload(const gpu::Device& device, std::string name, Scene scene) {
  auto c = std::make_unique<Case>(Case{std::move(name), std::move(scene), {}, nullptr});
  c->accel = buildSceneAccel(c->scene);
  c->gpu = std::make_unique<GpuScene>(device, c->scene, c->accel);
  return c;
}

// A smooth direct-lighting case: a grey floor under one square lamp, seen from above at an angle.
Scene floorUnderLamp() {
  Scene scene;
  scene.name = "floor under a lamp";
  Material floor;
  floor.name = "floor";
  floor.baseColorFactor = {0.6f, 0.6f, 0.6f, 1};
  floor.metallic = 0;
  floor.roughness = 1;
  Material lamp;
  lamp.name = "lamp";
  lamp.emissive = {4, 4, 4};
  scene.materials = {floor, lamp};
  MeshBuilder b("floor and lamp");
  b.quad({-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}, 0);
  b.quad({-1, 2, -1}, {1, 2, -1}, {1, 2, 1}, {-1, 2, 1}, 1);  // facing down
  scene.meshes.push_back(b.take());
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.sun.enabled = false;
  scene.environment.intensity = 0;
  scene.camera = {{0, 3.0f, 5.0f}, {0, 0, 0}, {0, 1, 0}, 50.0f};
  return scene;
}

struct Settings {
  Sampler sampler = Sampler::Sobol;
  LightSampler lights = LightSampler::Tree;
};

// `variance`: where to put the image's luminance variance per pixel (the denoiser's input), if anywhere.
Image render(const gpu::Device& device, const WavefrontProgram& program, Case& c, uint32_t spp, Settings settings,
             uint32_t first = 0, std::vector<float>* variance = nullptr) {
  RenderTargetDesc target{kWidth, kHeight};
  target.sampler = settings.sampler;
  target.lightSampler = settings.lights;
  Renderer renderer(device, program, *c.gpu, target);
  renderer.resetAccumulation(first);
  for (uint32_t s = 0; s < spp; ++s) renderer.renderFrame(c.scene.camera);
  if (variance != nullptr) *variance = renderer.readLuminanceVariance();
  return renderer.readImage();
}

// `spp` samples in two halves (independent samples at sample indices no measured image uses): their
// mean, and the variance of that mean per pixel and channel, (a - b)^2 / 4, which relMse takes off so
// that the reference's own noise does not count as the image's error.
struct Reference {
  Image mean, variance;
};

Reference reference(const gpu::Device& device, const WavefrontProgram& program, Case& c, uint32_t spp, LightSampler lights) {
  const Settings independent{Sampler::Independent, lights};
  const Image a = render(device, program, c, spp / 2, independent, kReferenceFirst);
  const Image b = render(device, program, c, spp / 2, independent, kReferenceFirst + spp / 2);
  Reference r{Image(a.size()), Image(a.size())};
  for (size_t i = 0; i < a.size(); ++i) {
    r.mean[i] = 0.5f * (a[i] + b[i]);
    r.variance[i] = 0.25f * (a[i] - b[i]) * (a[i] - b[i]);
  }
  return r;
}

// Relative mean squared error over pixels and RGB, the reference's variance taken off.
double relMse(const Image& x, const Reference& r) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(x[i]) - r.mean[i];
    sum += (d * d - r.variance[i]) / (double(r.mean[i]) * r.mean[i] + kEpsilon);
    ++n;
  }
  return std::max(sum / double(n), 1e-12);
}

// The least-squares slope of log y over log x.
double logSlope(const std::vector<std::pair<double, double>>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (auto [x, y] : points) {
    const double lx = std::log(x), ly = std::log(y);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  const double n = double(points.size());
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

double secondsOf(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void convergence(const gpu::Device& device, bool quick, std::ostream& md, nlohmann::json& results) {
  const uint32_t referenceSpp = quick ? 256 : 1024;
  const BuiltinProgram pt = *findBuiltinProgram("pathtracer");
  // Direct light only (the camera ray and its shadow ray: two rounds), and whole paths (the program's 16).
  const WavefrontProgram direct(device, ProgramDesc{std::string(pt.source), "pathtracer.wgsl", 2});
  const WavefrontProgram full(device, ProgramDesc{std::string(pt.source), "pathtracer.wgsl"});
  std::vector<std::unique_ptr<Case>> cases;
  cases.push_back(upload(device, "atrium", loadScene("atrium")));
  cases.push_back(upload(device, "2CylinderEngine",
                         loadScene("/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb")));
  cases.push_back(upload(device, "fern", loadScene(std::string(RTWAVE_SOURCE_DIR) + "/examples/assets/fern.gltf")));
  cases.push_back(upload(device, "lamps:1024", loadScene("lamps:1024")));
  Case& lamps = *cases.back();
  nlohmann::json& out = results["convergence"];

  md << "## Convergence: error at equal samples (pathtracer, " << kWidth << "x" << kHeight << ")\n\n"
     << "relMSE is the mean over pixels and RGB of (x - r)^2 / (r^2 + 0.01) against a reference r of " << referenceSpp
     << " independent samples at other sample indices, rendered in this run in two halves whose difference estimates the "
     << "reference's own noise, which is taken off. Lower is better; ratios are the baseline's error over the new one's.\n\n";

  // Samplers on direct light.
  std::cerr << "rtwave-bench: convergence: samplers\n";
  md << "### Owen-scrambled Sobol against independent samples (direct light, 16 spp)\n\n"
     << "| scene | independent | sobol | ratio |\n|---|---|---|---|\n";
  for (auto& c : cases) {
    const Reference ref = reference(device, direct, *c, referenceSpp, LightSampler::Tree);
    const double indep = relMse(render(device, direct, *c, 16, {Sampler::Independent}), ref);
    const double sobol = relMse(render(device, direct, *c, 16, {Sampler::Sobol}), ref);
    md << "| " << c->name << " | " << fmt("%.5f", indep) << " | " << fmt("%.5f", sobol) << " | **" << fmt("%.2f", indep / sobol)
       << "x** |\n";
    out["sampler"][c->name] = {{"independent", indep}, {"sobol", sobol}, {"ratio", indep / sobol}};
  }
  md << "\nGoal: >= 1.5x at 16 spp on direct-lit scenes.\n\n";

  // Convergence rate on a smooth case.
  std::cerr << "rtwave-bench: convergence: rate\n";
  auto smooth = upload(device, "floor under a lamp", floorUnderLamp());
  const Reference smoothRef = reference(device, direct, *smooth, 4 * referenceSpp, LightSampler::Tree);
  std::vector<std::pair<double, double>> curves[2];
  md << "### Convergence rate (direct light from a square lamp on a diffuse floor)\n\n| spp | independent RMSE | sobol RMSE |\n|---|---|---|\n";
  for (uint32_t spp = 1; spp <= 256; spp *= 4) {
    const double e[2] = {std::sqrt(relMse(render(device, direct, *smooth, spp, {Sampler::Independent}), smoothRef)),
                         std::sqrt(relMse(render(device, direct, *smooth, spp, {Sampler::Sobol}), smoothRef))};
    for (int k = 0; k < 2; ++k) curves[k].push_back({double(spp), e[k]});
    md << "| " << spp << " | " << fmt("%.5f", e[0]) << " | " << fmt("%.5f", e[1]) << " |\n";
  }
  const double slopes[2] = {logSlope(curves[0]), logSlope(curves[1])};
  md << "\nSlope of log RMSE over log spp: independent **" << fmt("%.2f", slopes[0]) << "**, sobol **" << fmt("%.2f", slopes[1])
     << "** (goal: sobol steeper than -0.5).\n\n";
  out["rate"] = {{"independent_slope", slopes[0]}, {"sobol_slope", slopes[1]}};

  // Light selection on the many-light scene.
  std::cerr << "rtwave-bench: convergence: light selection\n";
  md << "### Light tree against power alone (lamps:1024: 2,048 emissive triangles, 16 spp)\n\n"
     << "| light | power | tree | ratio |\n|---|---|---|---|\n";
  for (auto [label, program] : {std::pair{"direct (depth 2)", &direct}, std::pair{"whole paths (depth 16)", &full}}) {
    const Reference ref = reference(device, *program, lamps, referenceSpp, LightSampler::Tree);
    const double power = relMse(render(device, *program, lamps, 16, {Sampler::Sobol, LightSampler::Power}), ref);
    const double tree = relMse(render(device, *program, lamps, 16, {Sampler::Sobol, LightSampler::Tree}), ref);
    md << "| " << label << " | " << fmt("%.5f", power) << " | " << fmt("%.5f", tree) << " | **" << fmt("%.2f", power / tree) << "x** |\n";
    out["light_tree"][program == &direct ? "direct" : "paths"] = {{"power", power}, {"tree", tree}, {"ratio", power / tree}};
  }
  md << "\nGoal: >= 3x at equal spp.\n\n";

  // The denoiser on whole paths.
  std::cerr << "rtwave-bench: convergence: denoising\n";
  md << "### Denoised 16 spp against raw (whole paths)\n\n"
     << "| scene | raw 16 spp | denoised 16 spp | raw 256 spp | denoised 16 / raw 256 |\n|---|---|---|---|---|\n";
  for (auto& c : cases) {
    const Reference ref = reference(device, full, *c, referenceSpp, LightSampler::Tree);
    std::vector<float> variance;
    const Image raw16 = render(device, full, *c, 16, {}, 0, &variance);
    GuidedDenoiser denoiser(device, *c->gpu, kWidth, kHeight);
    const double e16 = relMse(raw16, ref), d16 = relMse(denoiser.denoise(raw16, c->scene.camera, variance), ref);
    const double e256 = relMse(render(device, full, *c, 256, {}), ref);
    md << "| " << c->name << " | " << fmt("%.5f", e16) << " | " << fmt("%.5f", d16) << " | " << fmt("%.5f", e256) << " | **"
       << fmt("%.2f", d16 / e256) << "** |\n";
    out["denoise"][c->name] = {{"raw16", e16}, {"denoised16", d16}, {"raw256", e256}};
  }
  md << "\nGoal: denoised 16 spp at most raw 256 spp's error (a ratio <= 1).\n\n";

  // The denoiser's cost against a 1-spp frame, at 640x360 on the atrium (wall clock, the device idle after each).
  Case& atrium = *cases.front();
  RenderTargetDesc target{640, 360};
  Renderer renderer(device, full, *atrium.gpu, target);
  GuidedDenoiser denoiser(device, *atrium.gpu, 640, 360);
  renderer.renderFrame(atrium.scene.camera);
  device.waitIdle();
  const double guides = secondsOf([&] {
    denoiser.denoiseInPlace(renderer, atrium.scene.camera, true);
    device.waitIdle();
  });
  std::vector<double> frames, filters;
  for (int k = 0; k < 5; ++k) {
    frames.push_back(secondsOf([&] {
      renderer.renderFrame(atrium.scene.camera);
      device.waitIdle();
    }));
    filters.push_back(secondsOf([&] {
      denoiser.denoiseInPlace(renderer, atrium.scene.camera, false);
      device.waitIdle();
    }));
  }
  std::sort(frames.begin(), frames.end());
  std::sort(filters.begin(), filters.end());
  const double frame = frames[2], filter = filters[2];
  md << "Denoiser cost, atrium 640x360: **" << fmt("%.1f", 1e3 * filter) << " ms** against a 1-spp path-traced frame of "
     << fmt("%.1f", 1e3 * frame) << " ms: **" << fmt("%.1f", 100 * filter / frame) << "%** (goal <= 15%; medians of 5, wall clock). "
     << "Its guides (the albedo and normal AOVs, rendered again only when the view changes) took " << fmt("%.1f", 1e3 * guides)
     << " ms with the filter.\n\n"
     << "Not measured yet: ReSTIR DI against no reuse (not built).\n\n";
  out["denoise_cost"] = {{"filter_ms", 1e3 * filter}, {"frame_ms", 1e3 * frame}, {"share", filter / frame}, {"guides_ms", 1e3 * guides}};

  // A moving view, as `view` shows it: the camera turns every frame and each frame has one new
  // sample, shown raw, temporally accumulated, or accumulated and then filtered.
  std::cerr << "rtwave-bench: convergence: temporal stability\n";
  constexpr int kFrames = 16;
  const Camera start = atrium.scene.camera;
  const auto cameraAt = [&](int k) {
    Camera c = start;
    const Vec3 d = c.target - c.eye;
    const float a = 0.004f * float(k);  // radians a frame about the vertical
    c.target = c.eye + Vec3{d.x * std::cos(a) - d.z * std::sin(a), d.y, d.x * std::sin(a) + d.z * std::cos(a)};
    return c;
  };
  atrium.scene.camera = cameraAt(kFrames - 1);
  const Reference last = reference(device, full, atrium, referenceSpp, LightSampler::Tree);
  atrium.scene.camera = start;
  md << "### A moving view (atrium, the camera turning 0.23° a frame, one sample a frame, " << kFrames << " frames)\n\n"
     << "Flicker: the mean change of a pixel's luminance from one frame to the next, over the mean luminance (the turn itself "
     << "moves the image by under a pixel a frame). relMSE: of the last frame, against its reference.\n\n"
     << "| shown | flicker | last frame relMSE |\n|---|---|---|\n";
  for (auto [label, filters] : {std::pair{"raw", FrameFilters{false, false}}, std::pair{"temporal", FrameFilters{false, true}},
                                std::pair{"temporal + denoised", FrameFilters{true, true}}}) {
    Renderer view(device, full, *atrium.gpu, RenderTargetDesc{kWidth, kHeight});
    GuidedDenoiser filter(device, *atrium.gpu, kWidth, kHeight, kDefaultRayStateBytes, GuidedDenoiser::kInteractiveAlbedoSamples,
                          filters);
    Image previous, shown;
    double change = 0, level = 0;
    for (int k = 0; k < kFrames; ++k) {
      view.resetAccumulation(view.firstSample() + view.samples());
      view.renderFrame(cameraAt(k));
      view.waitFrame();
      if (filters.spatial || filters.temporal) filter.denoiseInPlace(view, cameraAt(k), true);
      shown = view.readImage();
      for (size_t i = 0; k > 0 && i < shown.size(); i += 4) {
        const auto y = [](const Image& im, size_t j) { return 0.2126 * im[j] + 0.7152 * im[j + 1] + 0.0722 * im[j + 2]; };
        change += std::abs(y(shown, i) - y(previous, i));
        level += y(shown, i);
      }
      previous = shown;
    }
    const double flicker = change / std::max(level, 1e-9), error = relMse(shown, last);
    md << "| " << label << " | " << fmt("%.3f", flicker) << " | " << fmt("%.5f", error) << " |\n";
    out["moving_view"][label] = {{"flicker", flicker}, {"last_relmse", error}};
  }
  md << "\n";
}

}  // namespace rtwave::bench
