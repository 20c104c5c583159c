// Conversions between WebGPU's string views and enums and C++ strings.
#pragma once

#include <string>
#include <string_view>

#include "rtwave/gpu/webgpu.h"

namespace rtwave::gpu {

inline WGPUStringView toView(std::string_view s) noexcept { return {s.data(), s.size()}; }

inline std::string toString(WGPUStringView s) {
  if (s.data == nullptr) return {};
  return s.length == WGPU_STRLEN ? std::string(s.data) : std::string(s.data, s.length);
}

std::string_view backendName(WGPUBackendType type) noexcept;
std::string_view adapterTypeName(WGPUAdapterType type) noexcept;
std::string_view errorTypeName(WGPUErrorType type) noexcept;
// The WebGPU spelling ("timestamp-query"); Dawn's own features come back as "dawn-feature-0xNNNNN".
std::string featureName(WGPUFeatureName feature);

}  // namespace rtwave::gpu
