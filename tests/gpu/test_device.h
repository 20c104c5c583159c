// The device every GPU test runs on: the CPU adapter (lavapipe) unless $RTWAVE_ADAPTER names another,
// so that CI and every developer machine test the same driver.
#pragma once

#include <cstdlib>

#include "rtwave/gpu/device.h"

namespace rtwave::test {

inline gpu::DeviceOptions testDeviceOptions() {
  gpu::DeviceOptions options;
  const char* env = std::getenv("RTWAVE_ADAPTER");
  options.adapter = (env != nullptr && *env != '\0') ? env : "cpu";
  return options;
}

inline gpu::Device makeTestDevice() { return gpu::Device::create(testDeviceOptions()); }

}  // namespace rtwave::test
