#include "rtwave/gpu/timestamps.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "rtwave/gpu/buffer.h"
#include "rtwave/gpu/handle.h"
#include "gpu/strings.h"

namespace rtwave::gpu {

namespace {

enum class SlotState { Idle, Recorded, Mapping, Mapped, Failed };

struct Slot {
  Buffer staging;
  SlotState state = SlotState::Idle;
  uint64_t frame = 0;
  uint32_t passCount = 0;
  WGPUFuture future{};
};

}  // namespace

struct PassTimer::State {
  const Device* device = nullptr;
  bool enabled = false;
  uint32_t maxPasses = 0;
  QuerySetHandle querySet;
  Buffer resolve;
  std::vector<Slot> slots;  // sized once; map callbacks hold pointers into it
  std::vector<WGPUPassTimestampWrites> writes;
  Slot* pending = nullptr;  // filled by endFrame, mapped by submitted()
  std::optional<PassTimings> latest;  // newest arrived, not yet returned by poll()
  uint64_t dropped = 0;

  void settle() {
    for (Slot& slot : slots)
      if (slot.state == SlotState::Mapping && !device->tryWait(slot.future)) slot.state = SlotState::Failed;
  }

  // Reads every mapped slot into `latest` (keeping the newest frame) and frees it.
  void collect() {
    std::optional<PassTimings>& newest = latest;
    for (Slot& slot : slots) {
      if (slot.state == SlotState::Failed) {
        slot.state = SlotState::Idle;
        continue;
      }
      if (slot.state != SlotState::Mapped) continue;
      std::vector<uint64_t> ticks(slot.passCount * 2);
      const void* data = wgpuBufferGetConstMappedRange(slot.staging.get(), 0, ticks.size() * 8);
      if (data != nullptr && (!newest || slot.frame > newest->frame)) {
        std::memcpy(ticks.data(), data, ticks.size() * 8);
        PassTimings t;
        t.frame = slot.frame;
        t.nanoseconds = ticks;
        for (uint32_t i = 0; i < slot.passCount; ++i) {
          const uint64_t begin = ticks[2 * i], end = ticks[2 * i + 1];
          // WebGPU timestamps are nanoseconds; a pair out of order (allowed by the spec) reads as 0.
          t.microseconds.push_back(end > begin ? static_cast<double>(end - begin) / 1000.0 : 0.0);
        }
        newest = std::move(t);
      }
      wgpuBufferUnmap(slot.staging.get());
      slot.state = SlotState::Idle;
    }
  }

  std::optional<PassTimings> take() {
    collect();
    return std::exchange(latest, std::nullopt);
  }
};

PassTimer::PassTimer(const Device& device, uint32_t maxPasses, uint32_t ringSize)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.device = &device;
  s.maxPasses = std::min(maxPasses, kMaxTimedPasses);
  s.enabled = device.hasFeature(WGPUFeatureName_TimestampQuery) && s.maxPasses > 0;
  if (!s.enabled) return;
  maxPasses = s.maxPasses;
  WGPUQuerySetDescriptor desc{};
  desc.label = toView("pass timestamps");
  desc.type = WGPUQueryType_Timestamp;
  desc.count = maxPasses * 2;
  s.querySet = device.scoped("creating the timestamp query set",
                             [&] { return QuerySetHandle(wgpuDeviceCreateQuerySet(device.get(), &desc)); });
  const uint64_t bytes = uint64_t{maxPasses} * 16;
  s.resolve = Buffer::create(device, bytes, WGPUBufferUsage_QueryResolve | WGPUBufferUsage_CopySrc,
                             "timestamp resolve");
  s.slots.resize(ringSize);
  for (Slot& slot : s.slots)
    slot.staging = Buffer::create(device, bytes, WGPUBufferUsage_MapRead | WGPUBufferUsage_CopyDst,
                                  "timestamp readback");
  s.writes.resize(maxPasses);
  for (uint32_t i = 0; i < maxPasses; ++i) {
    s.writes[i].querySet = s.querySet.get();
    s.writes[i].beginningOfPassWriteIndex = 2 * i;
    s.writes[i].endOfPassWriteIndex = 2 * i + 1;
  }
}

PassTimer::PassTimer(PassTimer&&) noexcept = default;
PassTimer& PassTimer::operator=(PassTimer&& other) noexcept {
  if (this != &other) {
    if (state_) state_->settle();
    state_ = std::move(other.state_);
  }
  return *this;
}
PassTimer::~PassTimer() {
  if (state_) state_->settle();
}

bool PassTimer::enabled() const noexcept { return state_->enabled; }
uint32_t PassTimer::maxPasses() const noexcept { return state_->maxPasses; }
uint64_t PassTimer::droppedFrames() const noexcept { return state_->dropped; }

const WGPUPassTimestampWrites* PassTimer::pass(uint32_t index) const noexcept {
  if (!state_->enabled || index >= state_->maxPasses) return nullptr;
  return &state_->writes[index];
}

void PassTimer::endFrame(WGPUCommandEncoder encoder, uint32_t passCount, uint64_t frame) {
  State& s = *state_;
  if (!s.enabled || passCount == 0) return;
  s.collect();  // frees slots whose results arrived; poll() still returns the newest
  Slot* free = nullptr;
  for (Slot& slot : s.slots)
    if (slot.state == SlotState::Idle) {
      free = &slot;
      break;
    }
  if (free == nullptr) {
    ++s.dropped;
    return;
  }
  passCount = std::min(passCount, s.maxPasses);
  wgpuCommandEncoderResolveQuerySet(encoder, s.querySet.get(), 0, passCount * 2, s.resolve.get(), 0);
  wgpuCommandEncoderCopyBufferToBuffer(encoder, s.resolve.get(), 0, free->staging.get(), 0,
                                       uint64_t{passCount} * 16);
  free->state = SlotState::Recorded;
  free->frame = frame;
  free->passCount = passCount;
  s.pending = free;
}

void PassTimer::submitted() {
  State& s = *state_;
  if (s.pending == nullptr) return;
  Slot* slot = s.pending;
  s.pending = nullptr;
  WGPUBufferMapCallbackInfo callback{};
  callback.mode = WGPUCallbackMode_AllowProcessEvents;
  callback.callback = [](WGPUMapAsyncStatus status, WGPUStringView, void* userdata, void*) {
    static_cast<Slot*>(userdata)->state =
        status == WGPUMapAsyncStatus_Success ? SlotState::Mapped : SlotState::Failed;
  };
  callback.userdata1 = slot;
  slot->state = SlotState::Mapping;
  slot->future = wgpuBufferMapAsync(slot->staging.get(), WGPUMapMode_Read, 0, uint64_t{slot->passCount} * 16,
                                    callback);
}

std::optional<PassTimings> PassTimer::poll() {
  if (!state_->enabled) return std::nullopt;
  state_->device->processEvents();
  return state_->take();
}

std::optional<PassTimings> PassTimer::flush() {
  if (!state_->enabled) return std::nullopt;
  state_->settle();
  return state_->take();
}

}  // namespace rtwave::gpu
