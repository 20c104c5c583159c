// Per-pass GPU timings over several frames: the medians and spreads `rtwave bench` and the
// benchmarks report.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rtwave/trace/wavefront.h"

namespace rtwave {

struct PassStat {
  std::string name;
  double medianUs = 0, minUs = 0, maxUs = 0;
};

struct FrameTimings {
  std::vector<PassStat> passes;  // in pass order, the timed ones (PassTimer::maxPasses)
  PassStat total;                // sum of the timed passes of a frame
  uint32_t untimedPasses = 0;    // passes past what one query set holds (kMaxTimedPasses)
  FrameStats rays;               // of the last frame
  uint32_t frames = 0;
  double wallSecondsPerFrame = 0;  // CPU-side, submit to readback, for adapters without timestamps
  bool timestamps = false;
};

// Renders `warmup` frames, then `frames` frames, waiting for each one's timestamps (flush), and
// summarises them. The same camera every frame; accumulation continues across them. `onFrame` (when
// set) hears of each frame before it is rendered: its index among the warm-up or measured frames.
FrameTimings measureFrames(Renderer& renderer, const Camera& camera, uint32_t warmup, uint32_t frames,
                           const std::function<void(uint32_t frame, bool warmup)>& onFrame = {});

// Sum of the medians of passes whose name starts with `prefix` ("TRACE" -> every TRACE round).
double medianOf(const FrameTimings& t, const std::string& prefix);

// The HUD line (the CLI's view, the web viewer) from a frame's timings: GENERATE, TRACE (all
// rounds), SHADE (all rounds), total, rays/s.
std::string hudLine(const std::vector<std::string>& names, const gpu::PassTimings& t, uint64_t rays);

}  // namespace rtwave
