// The GPU layer's platform in the browser: rtwave.js implements wgpuInstanceWaitAny by suspending
// the wasm call on the WebGPU promise itself (JSPI), so one call waits.
#include <cstdint>

#include "gpu/platform.h"
#include "rtwave/error.h"

namespace rtwave::gpu {

bool waitFuture(WGPUInstance instance, WGPUFuture future, double timeoutSeconds) {
  WGPUFutureWaitInfo info{future, 0};
  const uint64_t nanoseconds = timeoutSeconds > 0 ? uint64_t(timeoutSeconds * 1e9) : UINT64_MAX;
  const WGPUWaitStatus status = wgpuInstanceWaitAny(instance, 1, &info, nanoseconds);
  if (status == WGPUWaitStatus_TimedOut) return false;
  if (status != WGPUWaitStatus_Success)
    throw GpuError("wgpuInstanceWaitAny failed (status " + std::to_string(status) + ")");
  return info.completed != 0;
}

std::string diagnoseNoAdapter(const std::string& implementationMessage) {
  std::string text = "no WebGPU adapter found";
  if (!implementationMessage.empty()) text += " (the browser: " + implementationMessage + ")";
  return text + ": the browser has navigator.gpu but offered no adapter. Chromium needs --enable-unsafe-webgpu on "
                "Linux; Firefox needs dom.webgpu.enabled (and gfx.webgpu.ignore-blocklist for a CPU adapter)";
}

}  // namespace rtwave::gpu
