// rtwave bench SCENE: per-pass GPU times (median and spread over frames after a warm-up), rays per
// frame by kind and rays per second; --json writes the same figures with adapter, scene, size, date.
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "frame_setup.h"
#include "gpu/strings.h"
#include "trace/frame_timing.h"

namespace rtwave::cli {

namespace {

struct BenchOptions {
  FrameOptions frame;
  std::string framesText = "20";  // N, or A:B[:STEP]: animated frames at times frame / fps
  double fps = 24;
  uint32_t frames = 20;
  uint32_t warmup = 3;
  std::string json;
};

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

int runBench(const BenchOptions& o) {
  std::optional<StatusLine> status(std::in_place);
  FrameSetup s = prepareFrame(o.frame, *status);
  Renderer renderer(s.device, *s.program, *s.gpuScene, s.target());
  // The driver compiles the pipelines in the first frame: before anything is timed.
  renderFirstFrame(renderer, s.camera, *status, "first frame (not measured)");
  // --frames A:B[:STEP]: each measured frame a new pose (the warm-up at the first), so DEFORM, the
  // refit and the TLAS build are measured as an animation runs them.
  const std::vector<int64_t> sequence = o.framesText.find(':') != std::string::npos ? parseFrames(o.framesText).frames() : std::vector<int64_t>{};
  const uint32_t measured = sequence.empty() ? o.frames : uint32_t(sequence.size());
  const FrameTimings t = measureFrames(renderer, s.camera, o.warmup, measured, [&](uint32_t frame, bool warmup) {
    status->set(warmup ? "warm-up frame " + std::to_string(frame + 1) + "/" + std::to_string(o.warmup)
                       : "measuring frame " + std::to_string(frame + 1) + "/" + std::to_string(measured));
    if (!sequence.empty()) {
      s.setTime(double(sequence[warmup ? 0 : frame]) / o.fps);
      renderer.resetAccumulation();
    }
  });
  status.reset();
  const gpu::AdapterInfo& adapter = s.device.adapterInfo();
  std::cout << "adapter: " << adapter.name() << " (" << gpu::backendName(adapter.backend) << ", "
            << gpu::adapterTypeName(adapter.type) << ")\n"
            << "scene: " << o.frame.scene << " (" << s.scene.instances.size() << " instances, "
            << s.scene.instancedTriangleCount() << " triangles), program " << s.programName << ", " << o.frame.size
            << ", " << measured << (sequence.empty() ? "" : " animated") << " frames after " << o.warmup << " warm-up frames\n";
  if (s.program->mode() == ExecutionMode::Wavefront)
    std::cout << "ray state: " << std::fixed << std::setprecision(1) << double(renderer.rayStateBytes()) / 1e6 << " MB ("
              << renderer.rayCapacity() << " slots per buffer, payload " << s.program->payloadStride() << " bytes), "
              << renderer.tileCount() << (renderer.tileCount() == 1 ? " tile" : " tiles") << " of up to "
              << renderer.tilePixels() << " pixels\n";
  const double traceUs = medianOf(t, "TRACE");
  if (!t.timestamps) {
    std::cout << "timestamp-query is not available on this adapter: no per-pass times; " << std::fixed << std::setprecision(2)
              << t.wallSecondsPerFrame * 1000 << " ms per frame (wall clock)\n";
  } else {
    std::cout << std::left << std::setw(22) << "pass" << std::right << std::setw(12) << "median us" << std::setw(12) << "min us"
              << std::setw(12) << "max us" << "\n";
    for (const PassStat& p : t.passes)
      std::cout << std::left << std::setw(22) << p.name << std::right << std::fixed << std::setprecision(1) << std::setw(12)
                << p.medianUs << std::setw(12) << p.minUs << std::setw(12) << p.maxUs << "\n";
    std::cout << std::left << std::setw(22) << "total" << std::right << std::setw(12) << t.total.medianUs << std::setw(12)
              << t.total.minUs << std::setw(12) << t.total.maxUs << "\n";
    if (t.untimedPasses > 0)
      std::cout << "note: the last " << t.untimedPasses << " of " << t.passes.size() + t.untimedPasses
                << " passes are not timed (a WebGPU query set holds " << gpu::kMaxTimedPasses
                << " passes); the total covers the timed ones\n";
  }
  const FrameStats& r = t.rays;
  warnAboutLostRays(r, *s.program);
  const double frameUs = t.timestamps ? t.total.medianUs : t.wallSecondsPerFrame * 1e6;
  std::cout << "rays per frame: " << r.primary << " primary, " << r.secondary << " secondary, " << r.shadow << " shadow; "
            << r.traced << " traced, " << r.overflowed << " overflowed\n"
            << std::setprecision(2) << "rays/s: " << (frameUs > 0 ? r.traced / frameUs : 0) << " M per frame time";
  if (t.timestamps && traceUs > 0) std::cout << ", " << r.traced / traceUs << " M in TRACE";
  std::cout << "\n";
  if (!o.json.empty()) {
    nlohmann::json j;
    j["date"] = utcNow();
    j["adapter"] = {{"name", adapter.name()}, {"vendor", adapter.vendor}, {"backend", std::string(gpu::backendName(adapter.backend))},
                    {"type", std::string(gpu::adapterTypeName(adapter.type))}};
    j["scene"] = {{"name", o.frame.scene}, {"instances", s.scene.instances.size()}, {"triangles", s.scene.instancedTriangleCount()}};
    j["program"] = s.programName;
    j["size"] = {{"width", s.width}, {"height", s.height}};
    j["frames"] = measured;
    if (!sequence.empty()) j["animated_frames"] = {{"first", sequence.front()}, {"last", sequence.back()}, {"fps", o.fps}};
    j["warmup"] = o.warmup;
    j["timestamps"] = t.timestamps;
    j["untimed_passes"] = t.untimedPasses;
    j["ray_state"] = {{"bytes", renderer.rayStateBytes()}, {"tiles", renderer.tileCount()}, {"tile_pixels", renderer.tilePixels()},
                      {"payload_bytes", s.program->payloadStride()}};
    nlohmann::json passes = nlohmann::json::array();
    for (const PassStat& p : t.passes) passes.push_back({{"name", p.name}, {"median_us", p.medianUs}, {"min_us", p.minUs}, {"max_us", p.maxUs}});
    j["passes"] = passes;
    j["total"] = {{"median_us", t.total.medianUs}, {"min_us", t.total.minUs}, {"max_us", t.total.maxUs}};
    j["wall_ms_per_frame"] = t.wallSecondsPerFrame * 1000;
    j["rays"] = {{"primary", r.primary}, {"secondary", r.secondary}, {"shadow", r.shadow}, {"traced", r.traced}, {"overflowed", r.overflowed}};
    j["mrays_per_second"] = frameUs > 0 ? r.traced / frameUs : 0;
    std::ofstream out(o.json);
    if (!out) throw Error(o.json + ": cannot write the JSON file");
    out << j.dump(2) << "\n";
    std::cout << "wrote " << o.json << "\n";
  }
  return 0;
}

}  // namespace

Command addBenchCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("bench", "Time every pass of a frame with GPU timestamp queries");
  auto o = std::make_shared<BenchOptions>();
  addFrameOptions(cmd, o->frame);
  cmd->add_option("--frames", o->framesText,
                  "frames measured: N (at --time), or A:B[:STEP] to measure an animation's frames at times frame / --fps, "
                  "posed frame after frame")
      ->option_text("N|A:B[:STEP]")
      ->capture_default_str()
      ->check([](const std::string& text) -> std::string {
        if (text.find(':') != std::string::npos) return checkWith(parseFrames)(text);
        std::string copy = text;
        return numberIn(1, 100000, true)(copy);
      });
  cmd->add_option("--fps", o->fps, "frames per second of --frames A:B")
      ->option_text("F")
      ->capture_default_str()
      ->check(numberIn("--fps"));
  cmd->add_option("--warmup", o->warmup, "frames rendered before measuring")
      ->option_text("N")->capture_default_str()->check(numberIn(0, 1000, true));
  cmd->add_option("--json", o->json, "also write the figures, adapter, scene, size and date to this JSON file")
      ->option_text("FILE");
  return {cmd, [o] {
            if (o->framesText.find(':') == std::string::npos) o->frames = uint32_t(std::stoul(o->framesText));
            return runBench(*o);
          }};
}

}  // namespace rtwave::cli
