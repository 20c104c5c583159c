// rtwave render SCENE: renders to PNG, JPEG, PFM or OpenEXR, or writes a first-hit AOV.
#include <chrono>
#include <iomanip>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.h"
#include "frame_setup.h"
#include "programs/builtin_programs.h"

namespace rtwave::cli {

namespace {

struct RenderOptions {
  FrameOptions frame;
  DisplayTransform display;
  uint32_t spp = 1;
  std::string output = "render.png";
  std::string aov;
  std::string frames;  // --frames A:B[:STEP]: a sequence at times frame / fps
  double fps = 24;
  std::vector<std::string> given;  // the options on the command line, to warn about those that do not apply
};

// "[=====     ] 12/64 samples, 3.1 s left".
std::string sampleBar(uint32_t done, uint32_t total, double elapsedSeconds) {
  const int width = 30, filled = int(width * double(done) / total);
  char left[64] = "";
  if (done > 0) std::snprintf(left, sizeof left, ", %.1f s left", elapsedSeconds / done * (total - done));
  return "[" + std::string(size_t(filled), '=') + std::string(size_t(width - filled), ' ') + "] " + std::to_string(done) + "/" +
         std::to_string(total) + " samples" + left;
}

// AOV floats to a viewable PNG or JPEG: depth as grey (nearest white), normals as 0.5 n + 0.5, ids as colours.
std::vector<uint8_t> aovToPng(Aov kind, const std::vector<float>& rgba) {
  const size_t pixels = rgba.size() / 4;
  std::vector<float> shown(rgba.size(), 0.0f);
  float far = 0;
  for (size_t i = 0; i < pixels; ++i)
    if (std::isfinite(rgba[i * 4])) far = std::max(far, rgba[i * 4]);
  for (size_t i = 0; i < pixels; ++i) {
    const float* p = &rgba[i * 4];
    float* q = &shown[i * 4];
    q[3] = 1.0f;
    if (kind == Aov::Depth) {
      const float v = std::isfinite(p[0]) && far > 0 ? 1.0f - p[0] / far * 0.9f : 0.0f;
      q[0] = q[1] = q[2] = v;
    } else if (kind == Aov::Normal) {
      for (int c = 0; c < 3; ++c) q[c] = p[3] > 0 ? p[c] * 0.5f + 0.5f : 0.0f;
    } else if (p[0] >= 0) {
      const uint32_t h = uint32_t(p[0]) * 2654435761u;
      for (int c = 0; c < 3; ++c) q[c] = float((h >> (8 * c)) & 0xFF) / 255.0f;
    }
  }
  return toRgba8(shown);
}

// The frames to render: (time, output file) each; one without --frames.
std::vector<std::pair<double, std::string>> framesToRender(const RenderOptions& o) {
  if (o.frames.empty()) return {{o.frame.time, o.output}};
  warnIgnored(o.given, {"--time"}, "--frames renders at the frames' times (frame / --fps)");
  std::vector<std::pair<double, std::string>> out;
  for (int64_t f : parseFrames(o.frames).frames()) out.push_back({double(f) / o.fps, frameFileName(o.output, f)});
  return out;
}

int runRender(const RenderOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  StatusLine status;
  if (o.frames.empty()) warnIgnored(o.given, {"--fps"}, "it gives the times of --frames");
  const std::vector<std::pair<double, std::string>> frames = framesToRender(o);
  const auto frameLabel = [&](size_t i) {
    return frames.size() == 1 ? std::string() : "frame " + std::to_string(i + 1) + "/" + std::to_string(frames.size()) + ": ";
  };
  const auto report = [&](const std::string& path, std::chrono::steady_clock::time_point since) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
    StatusLine::clear();
    std::cout << "wrote " << path << " (" << o.frame.size << ", " << (o.aov.empty() ? std::to_string(o.spp) + " spp" : "aov " + o.aov)
              << ", " << std::fixed << std::setprecision(seconds < 10 ? 2 : 1) << seconds << " s)" << std::endl;
  };
  if (!o.aov.empty()) {
    warnIgnored(o.given, {"--spp", "--program", "--tonemap", "--exposure"}, "--aov writes a first-hit quantity");
    const Aov kind = *parseAov(o.aov);
    const std::string source(aovProgramSource());
    FrameSetup s = prepareFrame(o.frame, status, &source);
    gpu::Buffer params = gpu::Buffer::create(s.device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "aov kind");
    const uint64_t bytes = uint64_t(s.width) * s.height * 16;
    if (bytes > s.device.limits().maxBufferSize)
      throw Error("--aov at " + o.frame.size + " needs a buffer of " + std::to_string(bytes) + " bytes, over the device's maxBufferSize " +
                  std::to_string(s.device.limits().maxBufferSize));
    // Bound per tile: a tile's 16 bytes per pixel fit a binding, since its rays (128) do.
    Renderer renderer(s.device, *s.program, *s.gpuScene, s.target(1));
    gpu::Buffer out = gpu::Buffer::create(s.device, bytes, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "aov");
    const uint32_t k[4] = {uint32_t(kind), 0, 0, 0};
    gpu::uploadArray<uint32_t>(s.device, params, k);
    renderer.setUserBuffer(0, params.get());
    renderer.setUserBufferPerPixel(1, out.get(), 16);
    showStageProgress(renderer, status);
    for (size_t f = 0; f < frames.size(); ++f) {
      const auto start = f == 0 ? t0 : std::chrono::steady_clock::now();
      s.setTime(frames[f].first);
      gpu::fillWords(s.device, out, 0x7FC00000u);  // NaN: a pixel no stage wrote stays visible
      status.set(frameLabel(f) + "rendering the " + o.aov + " AOV");
      renderer.resetAccumulation();
      renderer.renderFrame(s.camera);
      renderer.waitFrame();
      const std::vector<float> values = gpu::readArray<float>(s.device, out, size_t(s.width) * s.height * 4);
      writeImage(frames[f].second, s.width, s.height, values, kind == Aov::Normal ? 3 : 1,
                 [kind](const std::vector<float>& v) { return aovToPng(kind, v); });
      report(frames[f].second, start);
    }
  } else {
    FrameSetup s = prepareFrame(o.frame, status);
    if (s.program->hasResolve())
      warnIgnored(o.given, {"--tonemap", "--exposure"}, s.program->file() + " declares its own resolve, which makes the display values");
    else if (imageKind(o.output) == ImageKind::Pfm || imageKind(o.output) == ImageKind::Exr)
      warnIgnored(o.given, {"--tonemap", "--exposure"}, o.output + " holds linear radiance");
    Renderer renderer(s.device, *s.program, *s.gpuScene, s.target());
    showStageProgress(renderer, status);
    for (size_t f = 0; f < frames.size(); ++f) {
      const auto start = std::chrono::steady_clock::now();
      s.setTime(frames[f].first);
      renderer.resetAccumulation();
      for (uint32_t i = 0; i < o.spp; ++i) {
        status.set(frameLabel(f) + sampleBar(i, o.spp, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
        renderer.renderFrame(s.camera);
        renderer.waitFrame();
      }
      status.set(frameLabel(f) + sampleBar(o.spp, o.spp, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
      const std::vector<float> image = renderer.readImage();
      warnAboutLostRays(renderer.readStats(), *s.program);
      writeImage(frames[f].second, s.width, s.height, image, 3,
                 [&](const std::vector<float>& v) { return displayPixels(*s.program, v, o.display); });
      report(frames[f].second, f == 0 ? t0 : start);
    }
  }
  return 0;
}

}  // namespace

Command addRenderCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to a PNG, JPEG, PFM or OpenEXR image");
  auto o = std::make_shared<RenderOptions>();
  addFrameOptions(cmd, o->frame);
  addDisplayOptions(cmd, o->display);
  cmd->add_option("--spp", o->spp, "samples per pixel, accumulated")
      ->option_text("N")->capture_default_str()->check(numberIn("--spp"));
  cmd->add_option("-o,--output", o->output,
                  ".png or .jpg (tone-mapped with --tonemap/--exposure, sRGB-encoded), or .pfm / .exr (linear radiance: the "
                  "mean over samples, no tone mapping, exposure or sRGB; an --aov depth, instance or primitive has one "
                  "channel)")
      ->option_text("FILE")
      ->capture_default_str()
      ->check(checkWith(imageKind));
  cmd->add_option("--aov", o->aov,
                  "write a first-hit quantity instead: depth (hit distance along the normalized ray; +inf for a miss), "
                  "normal (world shading normal; 0 for a miss), instance or primitive (index; -1 for a miss)")
      ->check(CLI::IsMember({"depth", "normal", "instance", "primitive"}));
  cmd->add_option("--frames", o->frames,
                  "render a sequence: frames FIRST..LAST (inclusive, every STEP-th) at times frame / --fps, one pipeline and "
                  "scene upload for all, into -o with a frame number (out_%04d.png)")
      ->option_text("A:B[:STEP]")
      ->check(checkWith(parseFrames));
  cmd->add_option("--fps", o->fps, "frames per second of --frames")
      ->option_text("F")
      ->capture_default_str()
      ->check(numberIn("--fps"));
  // Checked while parsing, so that a sequence without a frame number in -o exits 2 as options do.
  cmd->callback([o] {
    if (!o->frames.empty()) frameFileName(o->output, 0);
  });
  return {cmd, [o, cmd] {
            o->given = givenOptions(*cmd);
            return runRender(*o);
          }};
}

}  // namespace rtwave::cli
