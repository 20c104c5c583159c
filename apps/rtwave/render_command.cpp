// rtwave render SCENE: renders to PNG, JPEG, PFM or OpenEXR, or writes a first-hit AOV.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "frame_setup.h"
#include "shard.h"
#include "programs/aov_renderer.h"
#include "programs/builtin_programs.h"

namespace rtwave::cli {

namespace {

struct RenderOptions {
  FrameOptions frame;
  DisplayTransform display;
  uint32_t spp = 1;
  double timeLimit = 0;  // --time-limit: seconds of sampling per image (0: none); --spp then caps the samples
  std::string output = "render.png";
  std::string aov;
  std::string frames;  // --frames A:B[:STEP]: a sequence at times frame / fps
  double fps = 24;
  std::string shard;  // --shard K/N or N (SPEC §12)
  bool denoise = false;  // --denoise (SPEC §10)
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

// AOV floats to a viewable PNG or JPEG: depth as grey (nearest white), normals as 0.5 n + 0.5, albedo
// sRGB-encoded, ids as colours.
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
    } else if (kind == Aov::Albedo) {
      for (int c = 0; c < 3; ++c) q[c] = srgbEncode(std::clamp(p[c], 0.0f, 1.0f));
    } else if (p[0] >= 0) {
      const uint32_t h = uint32_t(p[0]) * 2654435761u;
      for (int c = 0; c < 3; ++c) q[c] = float((h >> (8 * c)) & 0xFF) / 255.0f;
    }
  }
  return toRgba8(shown);
}

// The frames this task renders: (frame time, output file) each; one without --frames. A shard of a
// sequence takes its turn of the frames; a shard of a still, an output named by its part's index
// where -o has a number in it (part_%02d.exr).
std::vector<std::pair<double, std::string>> framesToRender(const RenderOptions& o, const Shard& shard) {
  if (o.frames.empty()) {
    const bool numbered = shard.active() && o.output.find('%') != std::string::npos;
    return {{o.frame.time, numbered ? frameFileName(o.output, shard.index) : o.output}};
  }
  warnIgnored(o.given, {"--time"}, "--frames renders at the frames' times (frame / --fps)");
  std::vector<int64_t> frames = parseFrames(o.frames).frames();
  if (shard.active()) frames = framesOfShard(frames, shard);
  std::vector<std::pair<double, std::string>> out;
  for (int64_t f : frames) out.push_back({double(f) / o.fps, frameFileName(o.output, f)});
  return out;
}

// What a still's part cannot be: it holds exact sums, which only OpenEXR keeps, and merge adds
// sums, which a program's own resolve stage (run on the whole image) would not survive.
// With --time-limit and no --spp: samples until the time is spent, up to this many.
constexpr uint32_t kTimeLimitedSpp = 1u << 20;

// "[=====     ] 12 samples, 3.1 s of 10 s".
std::string timeBar(uint32_t done, double elapsedSeconds, double limitSeconds) {
  const int width = 30, filled = std::min(width, int(width * elapsedSeconds / limitSeconds));
  char text[96];
  std::snprintf(text, sizeof text, "] %u samples, %.1f s of %.4g s", done, elapsedSeconds, limitSeconds);
  return "[" + std::string(size_t(filled), '=') + std::string(size_t(width - filled), ' ') + text;
}

void checkStillPart(const RenderOptions& o, const std::string& output) {
  if (o.timeLimit > 0)
    throw Error("--time-limit makes the number of samples depend on the machine, and a still's parts need fixed sample ranges: "
                "give --spp alone, or shard a sequence (--frames)");
  if (!o.aov.empty())
    throw Error("--aov " + o.aov + " has one sample per pixel, which a still's parts cannot split: render it whole, or shard a "
                "sequence (--frames)");
  if (imageKind(output) != ImageKind::Exr)
    throw Error("-o " + output + ": a part of a still holds exact partial sums, which only OpenEXR keeps: name a .exr file "
                "(rtwave merge makes the PNG)");
}

int runRender(const RenderOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  StatusLine status;
  if (o.frames.empty()) warnIgnored(o.given, {"--fps"}, "it gives the times of --frames");
  const Shard shard = resolveShard(o.shard, [](const char* name) { return std::getenv(name); });
  if (shard.active())
    std::cout << "part " << shard.index << "/" << shard.count << " (" << shard.source
              << (shard.source == "--shard" ? ")" : "; --shard 0/1 renders everything)") << std::endl;
  const bool stillPart = shard.active() && o.frames.empty();
  const std::vector<std::pair<double, std::string>> frames = framesToRender(o, shard);
  if (stillPart) checkStillPart(o, frames[0].second);
  if (frames.empty()) {
    std::cout << "nothing to do: part " << shard.index << " of " << shard.count << " has no frames of --frames " << o.frames
              << std::endl;
    return kExitNothingToDo;
  }
  const auto frameLabel = [&](size_t i) {
    return frames.size() == 1 ? std::string() : "frame " + std::to_string(i + 1) + "/" + std::to_string(frames.size()) + ": ";
  };
  const auto report = [&](const std::string& path, const std::string& what, std::chrono::steady_clock::time_point since) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
    StatusLine::clear();
    std::cout << "wrote " << path << " (" << o.frame.size << ", " << what << ", " << std::fixed
              << std::setprecision(seconds < 10 ? 2 : 1) << seconds << " s)" << std::endl;
  };
  // A shard's re-run leaves what an earlier run finished; a render without one always writes.
  size_t skipped = 0;
  const auto finished = [&](const std::string& path, const FrameSetup& s, const ImageTags& tags,
                            std::optional<SampleRange> range = std::nullopt) {
    ImageTags required;  // a still's part: the same samples too
    if (range) required = {{"rtwave.firstSample", std::to_string(range->first)}, {"rtwave.samples", std::to_string(range->count)}};
    if (!shard.active() || !outputIsFinished(path, s.width, s.height, tags, required)) return false;
    StatusLine::clear();
    std::cout << "skipped " << path << ": finished by an earlier run of the same job" << std::endl;
    ++skipped;
    return true;
  };
  const auto done = [&] {
    if (skipped < frames.size()) return 0;
    std::cout << "nothing to do: every output of this part is finished" << std::endl;
    return kExitNothingToDo;
  };
  if (!o.aov.empty()) {
    warnIgnored(o.given, {"--spp", "--program", "--tonemap", "--exposure", "--denoise"}, "--aov writes a first-hit quantity");
    const Aov kind = *parseAov(o.aov);
    const std::string source(aovProgramSource());
    FrameSetup s = prepareFrame(o.frame, status, &source);
    const std::string scene = sceneIdentity(o.frame.scene, s.scene);
    AovRenderer aovs(s.device, *s.program, *s.gpuScene, s.width, s.height, s.maxRayStateBytes);
    showStageProgress(aovs.renderer(), status);
    for (size_t f = 0; f < frames.size(); ++f) {
      const auto start = f == 0 ? t0 : std::chrono::steady_clock::now();
      s.setTime(frames[f].first);  // first: the job's camera is the one at the frame's time
      const ImageTags tags = jobTags(o.frame, s, scene, "aov " + o.aov, o.display, frames[f].first);
      if (finished(frames[f].second, s, tags)) continue;
      status.set(frameLabel(f) + "rendering the " + o.aov + " AOV");
      const std::vector<float> values = aovs.render(kind, s.camera);
      writeImage(frames[f].second, s.width, s.height, values, kind == Aov::Normal || kind == Aov::Albedo ? 3 : 1,
                 [kind](const std::vector<float>& v) { return aovToPng(kind, v); }, tags);
      report(frames[f].second, "aov " + o.aov, start);
    }
    return done();
  }
  FrameSetup s = prepareFrame(o.frame, status);
  if (s.program->hasResolve()) {
    if (stillPart)
      throw Error(s.program->file() + " declares its own resolve stage, which runs on the whole image; the parts of a still hold "
                  "sums, and merge outputs their mean radiance: render it whole, or shard a sequence (--frames)");
    warnIgnored(o.given, {"--tonemap", "--exposure"}, s.program->file() + " declares its own resolve, which makes the display values");
  } else if (!stillPart && (imageKind(o.output) == ImageKind::Pfm || imageKind(o.output) == ImageKind::Exr)) {
    warnIgnored(o.given, {"--tonemap", "--exposure"}, o.output + " holds linear radiance");
  }
  if (o.denoise && s.program->hasResolve())
    throw Error("--denoise filters linear radiance, and " + s.program->file() + " declares its own resolve stage, which outputs display "
                "values: drop --denoise or the program's resolve");
  if (o.denoise && stillPart)
    throw Error("--denoise runs on the whole image, and a still's parts hold sums: render it whole, or shard a sequence (--frames)");
  // --denoise: the albedo and normal AOVs guide the denoiser, from the AOV program compiled beside the image's.
  std::unique_ptr<GuidedDenoiser> denoiser;
  if (o.denoise) {
    status.set("compiling shaders for the denoiser's AOVs");
    denoiser = std::make_unique<GuidedDenoiser>(s.device, *s.gpuScene, s.width, s.height, s.maxRayStateBytes);
    showStageProgress(denoiser->guideRenderer(), status);
  }
  const uint32_t spp = o.timeLimit > 0 && std::find(o.given.begin(), o.given.end(), "--spp") == o.given.end() ? kTimeLimitedSpp : o.spp;
  const SampleRange samples = stillPart ? sampleRange(o.spp, shard) : SampleRange{0, spp};
  const std::string scene = sceneIdentity(o.frame.scene, s.scene);
  Renderer renderer(s.device, *s.program, *s.gpuScene, s.target());
  showStageProgress(renderer, status);
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto start = std::chrono::steady_clock::now();
    const std::string& path = frames[f].second;
    s.setTime(frames[f].first);  // first: the job's camera is the one at the frame's time
    const std::string budget = std::to_string(spp) + (o.timeLimit > 0 ? " in at most " + formatFloat(float(o.timeLimit)) + " s" : "");
    const ImageTags tags = jobTags(o.frame, s, scene, budget + (o.denoise ? ", denoised" : ""), o.display, frames[f].first);
    if (finished(path, s, tags, stillPart ? std::optional(samples) : std::nullopt)) continue;
    renderer.resetAccumulation(samples.first);
    // --time-limit: one sample, then more until the limit has passed since it (the first sample of a
    // run compiles the shaders, which no budget should count).
    auto sampling = std::chrono::steady_clock::now();
    const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - sampling).count(); };
    const auto bar = [&](uint32_t done) {
      return frameLabel(f) + (o.timeLimit > 0 ? timeBar(done, seconds(), o.timeLimit) : sampleBar(done, samples.count, seconds()));
    };
    uint32_t rendered = 0;
    for (; rendered < samples.count && !(o.timeLimit > 0 && rendered > 0 && seconds() >= o.timeLimit); ++rendered) {
      status.set(bar(rendered));
      renderer.renderFrame(s.camera);
      renderer.waitFrame();
      if (rendered == 0 && o.timeLimit > 0) sampling = std::chrono::steady_clock::now();
    }
    status.set(bar(rendered));
    if (samples.count > 0) warnAboutLostRays(renderer.readStats(), *s.program);
    if (stillPart) {
      PixelSums sums = samples.count > 0 ? renderer.readSums() : PixelSums{s.width, s.height, samples.first, 0, {}};
      if (samples.count == 0) sums.words.assign(size_t(s.width) * s.height * kSumWordsPerPixel, 0u);
      writeAtomically(path, [&](const std::string& temporary) { writeSumsExr(temporary, sums, tags); });
      report(path, "samples " + std::to_string(samples.first) + ".." + std::to_string(int64_t(samples.first) + samples.count - 1) +
                       " of " + std::to_string(o.spp),
             f == 0 ? t0 : start);
      continue;
    }
    // Without its own resolve a program's image is the mean of the exact sums, computed here: the
    // same bits a merge of parts computes (SPEC §12).
    std::vector<float> image = s.program->hasResolve() ? renderer.readImage() : meanRadiance(renderer.readSums());
    if (denoiser) {
      status.set(frameLabel(f) + "denoising");
      image = denoiser->denoise(image, s.camera, renderer.readLuminanceVariance());
    }
    writeImage(path, s.width, s.height, image, 3, [&](const std::vector<float>& v) { return displayPixels(*s.program, v, o.display); },
               tags);
    report(path, std::to_string(rendered) + " spp", f == 0 ? t0 : start);
  }
  return done();
}

}  // namespace

Command addRenderCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to a PNG, JPEG, PFM or OpenEXR image");
  auto o = std::make_shared<RenderOptions>();
  addFrameOptions(cmd, o->frame);
  addDisplayOptions(cmd, o->display);
  cmd->add_option("--time-limit", o->timeLimit,
                  "sample each image for this many seconds after its first sample (which compiles the shaders); --spp, if "
                  "given, caps the samples")
      ->option_text("SECONDS")
      ->check(numberIn(0.001, 1e7));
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
                  "write a per-pixel quantity instead: depth (first-hit distance along the normalized ray; +inf for a "
                  "miss), instance or primitive (the first hit's index; -1 for a miss), or at the first non-specular hit "
                  "(through mirrors and clear glass), normal (world shading normal, a unit vector; 0 for a miss) or "
                  "albedo (linear base colour in [0, 1]; 0 for a miss), as denoisers such as OIDN take them")
      ->check(CLI::IsMember({"depth", "normal", "instance", "primitive", "albedo"}));
  cmd->add_option("--frames", o->frames,
                  "render a sequence: frames FIRST..LAST (inclusive, every STEP-th) at times frame / --fps, one pipeline and "
                  "scene upload for all, into -o with a frame number (out_%04d.png)")
      ->option_text("A:B[:STEP]")
      ->check(checkWith(parseFrames));
  cmd->add_option("--fps", o->fps, "frames per second of --frames")
      ->option_text("F")
      ->capture_default_str()
      ->check(numberIn("--fps"));
  cmd->add_flag("--denoise", o->denoise,
               "denoise the linear image before the display transform (and in .pfm/.exr): edge-avoiding a-trous filtering "
               "guided by the albedo and normal AOVs and the distance to their hit, lighting demodulated by albedo");
  cmd->add_option("--shard", o->shard,
                  "render part K of N (from 0) of the job: every N-th frame of --frames from the K-th, or of a still, samples "
                  "K*spp/N onwards into an .exr of exact sums for rtwave merge. N alone takes K from $SLURM_ARRAY_TASK_ID or "
                  "$JOB_COMPLETION_INDEX; without --shard a Slurm job array's task takes its part itself. A part skips "
                  "outputs an earlier run of the same job finished, and exits 3 when nothing is left to do")
      ->option_text("K/N|N")
      ->check(checkWith(parseShard));
  // Checked while parsing, so that a sequence without a frame number in -o, or a still's part that
  // is not an .exr, exits 2 as options do.
  cmd->callback([o] {
    if (!o->frames.empty()) frameFileName(o->output, 0);
    if (!o->shard.empty() && o->frames.empty() && imageKind(o->output) != ImageKind::Exr)
      throw CLI::ValidationError("--shard", "a part of a still holds exact partial sums, which only OpenEXR keeps: -o must name a "
                                            ".exr file (rtwave merge makes the PNG)");
  });
  return {cmd, [o, cmd] {
            o->given = givenOptions(*cmd);
            return runRender(*o);
          }};
}

}  // namespace rtwave::cli
