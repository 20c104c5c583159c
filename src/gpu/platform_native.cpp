#include <dlfcn.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <thread>

#include "gpu/platform.h"
#include "rtwave/error.h"

namespace rtwave::gpu {

// Polls a future to completion, or until `timeoutSeconds` pass (0: no limit); false on a timeout.
// WaitAny with a zero timeout needs no instance feature; the short sleeps keep a waiting thread from
// competing with lavapipe's worker threads for the two cores.
bool waitFuture(WGPUInstance instance, WGPUFuture future, double timeoutSeconds) {
  const auto start = std::chrono::steady_clock::now();
  WGPUFutureWaitInfo info{future, 0};
  for (int spin = 0;; ++spin) {
    WGPUWaitStatus status = wgpuInstanceWaitAny(instance, 1, &info, 0);
    if (info.completed) return true;
    if (status != WGPUWaitStatus_Success && status != WGPUWaitStatus_TimedOut)
      throw GpuError("wgpuInstanceWaitAny failed (status " + std::to_string(status) + ")");
    wgpuInstanceProcessEvents(instance);
    if (spin > 64) {
      std::this_thread::sleep_for(std::chrono::microseconds(spin > 1000 ? 500 : 50));
      if (timeoutSeconds > 0 && (spin & 63) == 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeoutSeconds)
        return false;
    }
  }
}

namespace {

bool fileExists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

}  // namespace

std::string diagnoseNoAdapter(const std::string& dawnMessage) {
  std::ostringstream out;
  out << "no WebGPU adapter found";
  if (!dawnMessage.empty()) out << " (Dawn: " << dawnMessage << ")";
  out << ": ";
  if (void* loader = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL)) {
    dlclose(loader);
  } else {
    out << "the Vulkan loader libvulkan.so.1 is missing: install the Debian package libvulkan1";
    return out.str();
  }
  // The loader reads VK_DRIVER_FILES (or the older VK_ICD_FILENAMES) instead of the ICD folders when set.
  bool anyIcd = false, lavapipe = false;
  const char* override = std::getenv("VK_DRIVER_FILES");
  if (override == nullptr || *override == '\0') override = std::getenv("VK_ICD_FILENAMES");
  if (override != nullptr && *override != '\0') {
    std::stringstream files(override);
    for (std::string file; std::getline(files, file, ':');) {
      if (!fileExists(file)) continue;
      anyIcd = true;
      lavapipe = lavapipe || file.find("lvp") != std::string::npos;
    }
  } else {
    for (const char* dir : {"/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d"}) {
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        anyIcd = true;
        lavapipe = lavapipe || entry.path().filename().string().find("lvp") != std::string::npos;
      }
    }
  }
  if (!anyIcd) {
    out << "no Vulkan driver is installed: install mesa-vulkan-drivers from bookworm-backports "
           "(lavapipe, the CPU driver; ./setup.sh does this) or your GPU vendor's Vulkan driver";
  } else if (lavapipe) {
    out << "a Vulkan driver is installed but Dawn rejected it; bookworm's own mesa-vulkan-drivers "
           "(22.3) is rejected (\"shaderUniform*ArrayDynamicIndexing required\"): install "
           "mesa-vulkan-drivers >= 24 from bookworm-backports (./setup.sh does this)";
  } else {
    out << "a Vulkan driver is installed but offered no device Dawn accepts; for the CPU driver "
           "install mesa-vulkan-drivers from bookworm-backports";
  }
  return out.str();
}

}  // namespace rtwave::gpu
