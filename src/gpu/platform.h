// What the GPU layer needs from the platform it runs on: natively (platform_native.cpp) Dawn's own
// thread pool and the Vulkan loader, in the browser (web/src/platform_web.cpp) navigator.gpu on the one
// JavaScript thread.
#pragma once

#include <string>

#include "rtwave/gpu/webgpu.h"

#if !defined(__wasi__)
#include <mutex>
#endif

namespace rtwave::gpu {

// Waits for a future, or until `timeoutSeconds` pass (0: no limit); false on a timeout. Throws GpuError
// when the wait itself fails.
bool waitFuture(WGPUInstance instance, WGPUFuture future, double timeoutSeconds = 0);

// Why no adapter could be found, and what to install; `implementationMessage` is what the WebGPU
// implementation said, if anything.
std::string diagnoseNoAdapter(const std::string& implementationMessage);

#if defined(__wasi__)
// The browser calls back on the thread that waits: nothing to exclude.
struct CallbackMutex {
  void lock() {}
  void unlock() {}
};
#else
// Dawn may call back on its own threads.
using CallbackMutex = std::mutex;
#endif

}  // namespace rtwave::gpu
