#include "trace/frame_timing.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace rtwave {

namespace {

PassStat summarise(std::string name, std::vector<double> values) {
  PassStat s;
  s.name = std::move(name);
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.medianUs = values[values.size() / 2];
  s.minUs = values.front();
  s.maxUs = values.back();
  return s;
}

}  // namespace

FrameTimings measureFrames(Renderer& renderer, const Camera& camera, uint32_t warmup, uint32_t frames,
                           const std::function<void(uint32_t frame, bool warmup)>& onFrame) {
  gpu::PassTimer& timer = renderer.timer();
  for (uint32_t i = 0; i < warmup; ++i) {
    if (onFrame) onFrame(i, true);
    renderer.renderFrame(camera);
    renderer.waitFrame();
    timer.flush();
  }
  const auto& all = renderer.passNames();
  const std::vector<std::string> names(all.begin(), all.begin() + std::min<size_t>(all.size(), timer.maxPasses()));
  std::vector<std::vector<double>> perPass(names.size());
  std::vector<double> totals;
  FrameTimings out;
  out.timestamps = timer.enabled();
  out.untimedPasses = out.timestamps ? uint32_t(all.size() - names.size()) : 0;
  double wall = 0;
  for (uint32_t i = 0; i < frames; ++i) {
    if (onFrame) onFrame(i, false);
    const auto start = std::chrono::steady_clock::now();
    renderer.renderFrame(camera);
    renderer.waitFrame();
    std::optional<gpu::PassTimings> t = timer.flush();
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!t) continue;
    double total = 0;
    for (size_t p = 0; p < t->microseconds.size() && p < names.size(); ++p) {
      perPass[p].push_back(t->microseconds[p]);
      total += t->microseconds[p];
    }
    totals.push_back(total);
  }
  for (size_t p = 0; p < names.size(); ++p) out.passes.push_back(summarise(names[p], perPass[p]));
  out.total = summarise("total", totals);
  out.rays = renderer.readStats();
  out.frames = frames;
  out.wallSecondsPerFrame = frames ? wall / frames : 0;
  return out;
}

double medianOf(const FrameTimings& t, const std::string& prefix) {
  double sum = 0;
  for (const PassStat& p : t.passes)
    if (p.name.rfind(prefix, 0) == 0) sum += p.medianUs;
  return sum;
}

std::string hudLine(const std::vector<std::string>& names, const gpu::PassTimings& t, uint64_t rays) {
  double generate = 0, trace = 0, shade = 0, total = 0, deform = 0;
  bool deforms = false;
  for (size_t i = 0; i < t.microseconds.size() && i < names.size(); ++i) {
    const double us = t.microseconds[i];
    total += us;
    if (names[i] == "DEFORM" || names[i] == "BLAS refit") deform += us, deforms = true;
    if (names[i].rfind("GENERATE", 0) == 0) generate += us;
    if (names[i].rfind("TRACE", 0) == 0) trace += us;
    if (names[i].rfind("SHADE", 0) == 0) shade += us;
  }
  char buf[240];
  std::snprintf(buf, sizeof buf, "GENERATE %.2f ms | TRACE %.2f ms | SHADE %.2f ms | total %.2f ms | %.1f Mrays/s",
                generate / 1000, trace / 1000, shade / 1000, total / 1000, total > 0 ? rays / total : 0.0);
  if (!deforms) return buf;
  char motion[64];
  std::snprintf(motion, sizeof motion, "DEFORM + refit %.2f ms | ", deform / 1000);
  return motion + std::string(buf);
}

}  // namespace rtwave
