// GPU timestamp queries around compute passes, read back without stalling the frame: each frame's
// query results are resolved into a free slot of a small ring of staging buffers and mapped
// asynchronously, so they arrive one or more frames late. Where the device lacks timestamp-query,
// enabled() is false and every call is a no-op.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "rtwave/gpu/device.h"

namespace rtwave::gpu {

struct PassTimings {
  uint64_t frame = 0;                 // the frame number given to endFrame
  std::vector<double> microseconds;   // one per pass, in the order of the pass indices
  std::vector<uint64_t> nanoseconds;  // raw begin/end pairs: [2i] begin, [2i+1] end of pass i
};

// WebGPU caps a query set at 4096 queries: two per pass.
inline constexpr uint32_t kMaxTimedPasses = 2048;

class PassTimer {
 public:
  // Times up to `maxPasses` passes per frame (at most kMaxTimedPasses: passes past it go untimed);
  // `ringSize` frames may be in flight before one is dropped.
  PassTimer(const Device& device, uint32_t maxPasses, uint32_t ringSize = 3);
  PassTimer(PassTimer&&) noexcept;
  PassTimer& operator=(PassTimer&&) noexcept;
  ~PassTimer();  // waits for mappings in flight

  [[nodiscard]] bool enabled() const noexcept;
  [[nodiscard]] uint32_t maxPasses() const noexcept;

  // The timestamp writes for pass `index` (< maxPasses) of the frame being recorded; null when disabled.
  [[nodiscard]] const WGPUPassTimestampWrites* pass(uint32_t index) const noexcept;
  // After the frame's passes are recorded: resolves `passCount` passes into a free ring slot. When all
  // slots are still in flight this frame's timings are dropped (counted in droppedFrames()).
  void endFrame(WGPUCommandEncoder encoder, uint32_t passCount, uint64_t frame);
  // After the encoder's commands were submitted: starts mapping the slot endFrame filled.
  void submitted();
  // Non-blocking: the newest frame whose timings have arrived since the last call, if any.
  std::optional<PassTimings> poll();
  // Blocks until every frame in flight has arrived; returns the newest.
  std::optional<PassTimings> flush();
  [[nodiscard]] uint64_t droppedFrames() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rtwave::gpu
