// Instance -> adapter -> device, requested as futures and waited on; the one place where WebGPU's
// uncaptured errors and device loss become rtwave::GpuError.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rtwave/gpu/handle.h"
#include "rtwave/gpu/webgpu.h"

namespace rtwave::gpu {

// Which adapter to use. Spelled "cpu", "gpu", "default" or any other text, which is matched as a
// case-insensitive substring of the adapter's name (description, device, vendor, architecture).
struct AdapterChoice {
  enum class Kind { Default, Cpu, Gpu, Name };
  Kind kind = Kind::Default;
  std::string name;  // Kind::Name only
  std::string source = "--adapter";  // where the choice was spelled, for messages: "--adapter" or "$RTWAVE_ADAPTER"

  static AdapterChoice parse(std::string_view text);
  // `explicitChoice` when non-empty, else $RTWAVE_ADAPTER when set, else Default.
  static AdapterChoice resolve(std::string_view explicitChoice);
  [[nodiscard]] std::string describe() const;
};

struct AdapterInfo {
  std::string vendor, architecture, device, description;
  WGPUBackendType backend = WGPUBackendType_Undefined;
  WGPUAdapterType type = WGPUAdapterType_Unknown;
  uint32_t vendorId = 0, deviceId = 0;
  uint32_t subgroupMinSize = 0, subgroupMaxSize = 0;

  // The most specific non-empty of description / device / vendor.
  [[nodiscard]] std::string name() const;
};

// What the device is created with. Limits are the ones the wavefront pipeline cares about (SPEC §1):
// each is requested up to what the adapter offers; where the adapter offers less, the device gets the
// adapter's value and the shortfall is recorded in Device::limitNotes().
struct DeviceOptions {
  std::string adapter;  // see AdapterChoice; empty: $RTWAVE_ADAPTER, else the default choice

  // Wanted limits; unset: the documented default wish below. Setting one explicitly also prints the
  // shortfall, if any, to stderr.
  // Default 2 GiB: the 1080p payload store of the reference design is ~245 MB, 4K four times that.
  std::optional<uint64_t> maxBufferSize;
  // Default 1 GiB: lets one binding cover a 4K ray batch; lavapipe offers 128 MiB (the WebGPU default).
  std::optional<uint64_t> maxStorageBufferBindingSize;
  // Default 10: the pipeline itself needs 7 per stage, so this leaves the user 3 (lavapipe offers 10,
  // WebGPU's default of 8 leaves 1).
  std::optional<uint32_t> maxStorageBuffersPerShaderStage;
  // Default 65535 (WebGPU's default): one-dimensional dispatches of up to 16M threads at 256 a group.
  std::optional<uint32_t> maxComputeWorkgroupsPerDimension;
  // Default 32 KiB / 1024 / 1024: workgroup-local sorts in the TLAS build.
  std::optional<uint32_t> maxComputeWorkgroupStorageSize;
  std::optional<uint32_t> maxComputeInvocationsPerWorkgroup;
  std::optional<uint32_t> maxComputeWorkgroupSizeX;

  // Request WebGPU's default limits only, ignoring the wishes above (tests of the fallback paths).
  bool defaultLimitsOnly = false;
  // Request timestamp-query when the adapter offers it.
  bool timestamps = true;
  // The GPU watchdog: a wait for GPU work that takes longer throws GpuTimeoutError. 0: no limit.
  double gpuTimeoutSeconds = 0;
  // Called with the timeout's message just before GpuTimeoutError is thrown. A program that cannot
  // go on may end the process here (the rtwave tool does): unwinding would run destructors of
  // objects on a hung device, which may block in the driver.
  std::function<void(const std::string& message)> onGpuTimeout;
};

class Device {
 public:
  // Throws NoAdapterError (naming what is missing and the package that provides it) or GpuError.
  static Device create(const DeviceOptions& options = {});

  Device(Device&&) noexcept;
  Device& operator=(Device&&) noexcept;
  ~Device();

  [[nodiscard]] WGPUInstance instance() const noexcept;
  [[nodiscard]] WGPUAdapter adapter() const noexcept;
  [[nodiscard]] WGPUDevice get() const noexcept;
  [[nodiscard]] WGPUQueue queue() const noexcept;

  [[nodiscard]] const AdapterInfo& adapterInfo() const noexcept;
  [[nodiscard]] const WGPULimits& adapterLimits() const noexcept;
  [[nodiscard]] const std::vector<WGPUFeatureName>& adapterFeatures() const noexcept;
  [[nodiscard]] const WGPULimits& limits() const noexcept;  // what the device got
  [[nodiscard]] bool hasFeature(WGPUFeatureName feature) const noexcept;  // enabled on the device
  // "maxStorageBufferBindingSize: wanted 1073741824, adapter offers 134217728; using 134217728"
  [[nodiscard]] const std::vector<std::string>& limitNotes() const noexcept;

  // Blocks until `future` completes, processing this instance's events meanwhile. Does not check for
  // WebGPU errors (see throwIfError). Throws GpuTimeoutError when the GPU timeout passes first; from
  // then on the device counts as hung: every wait returns at once, and destroying the device
  // abandons it rather than wait for a queue that may never drain.
  void wait(WGPUFuture future) const;
  // The same without throwing, for destructors: false on a timeout (or when already hung).
  [[nodiscard]] bool tryWait(WGPUFuture future) const noexcept;
  [[nodiscard]] double gpuTimeoutSeconds() const noexcept;
  // Reports a timeout found by a tryWait: calls DeviceOptions::onGpuTimeout, then throws GpuTimeoutError.
  [[noreturn]] void failTimeout(const std::string& message) const;
  // A future that completes when all work submitted so far has finished.
  [[nodiscard]] WGPUFuture submittedWorkDone() const;
  // Processes pending callbacks without blocking.
  void processEvents() const;
  // Throws GpuError carrying every uncaptured error (or the loss) since the last call, then clears them.
  void throwIfError() const;
  // Submits one command buffer and reports errors raised while recording it.
  void submit(CommandBufferHandle commands) const;
  // Blocks until the queue is idle.
  void waitIdle() const;

  // Runs `make` inside a validation + out-of-memory error scope; throws GpuError("<what>: <message>")
  // if it raised one. Used where an error must be tied to the call that caused it.
  template <typename F>
  auto scoped(std::string_view what, F&& make) const {
    pushScopes();
    auto result = make();
    popScopes(what);
    return result;
  }
  // The same, returning the first error's text ("" when none) instead of throwing it: for callers
  // that have a better message to give (the browser build cannot catch).
  template <typename F>
  std::string scopedError(F&& make) const {
    pushScopes();
    make();
    return popScopesMessage();
  }

 private:
  struct State;
  explicit Device(std::unique_ptr<State> state) noexcept;
  void pushScopes() const;
  void popScopes(std::string_view what) const;
  std::string popScopesMessage() const;
  // False on a timeout, after which the device counts as hung; throws GpuError if WaitAny fails.
  bool waitWithinTimeout(WGPUFuture future) const;
  std::unique_ptr<State> state_;
};

// "2.5 s": seconds as messages print them.
std::string formatSeconds(double seconds);

}  // namespace rtwave::gpu
