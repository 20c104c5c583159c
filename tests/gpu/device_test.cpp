#include <gtest/gtest.h>

#include <algorithm>

#include "rtwave/gpu/device.h"
#include "gpu/strings.h"
#include "rtwave/error.h"
#include "test_device.h"

namespace rtwave {
namespace {

using gpu::AdapterChoice;

TEST(AdapterChoice, ParsesKindsAndNames) {
  EXPECT_EQ(AdapterChoice::parse("").kind, AdapterChoice::Kind::Default);
  EXPECT_EQ(AdapterChoice::parse("default").kind, AdapterChoice::Kind::Default);
  EXPECT_EQ(AdapterChoice::parse("CPU").kind, AdapterChoice::Kind::Cpu);
  EXPECT_EQ(AdapterChoice::parse("gpu").kind, AdapterChoice::Kind::Gpu);
  AdapterChoice named = AdapterChoice::parse("LLVMpipe");
  EXPECT_EQ(named.kind, AdapterChoice::Kind::Name);
  EXPECT_EQ(named.name, "llvmpipe");
}

TEST(AdapterChoice, ExplicitChoiceBeatsEnvironment) {
  ::setenv("RTWAVE_ADAPTER", "gpu", 1);
  EXPECT_EQ(AdapterChoice::resolve("cpu").kind, AdapterChoice::Kind::Cpu);
  EXPECT_EQ(AdapterChoice::resolve("").kind, AdapterChoice::Kind::Gpu);
  ::unsetenv("RTWAVE_ADAPTER");
  EXPECT_EQ(AdapterChoice::resolve("").kind, AdapterChoice::Kind::Default);
}

// SPEC §1: the device is created with the pipeline's limits requested up to what the adapter offers.
TEST(Device, CpuAdapterGetsTheSpecLimits) {
  gpu::Device device = test::makeTestDevice();
  const gpu::AdapterInfo& info = device.adapterInfo();
  if (test::testDeviceOptions().adapter == "cpu") {
    EXPECT_EQ(info.type, WGPUAdapterType_CPU) << info.name();
    EXPECT_EQ(info.backend, WGPUBackendType_Vulkan) << info.name();
  }
  const WGPULimits& a = device.adapterLimits();
  const WGPULimits& d = device.limits();
  EXPECT_EQ(d.maxStorageBufferBindingSize, std::min<uint64_t>(a.maxStorageBufferBindingSize, 1ull << 30));
  EXPECT_EQ(d.maxBufferSize, std::min<uint64_t>(a.maxBufferSize, 2ull << 30));
  EXPECT_EQ(d.maxStorageBuffersPerShaderStage, std::min<uint32_t>(a.maxStorageBuffersPerShaderStage, 10));
  EXPECT_EQ(d.maxComputeWorkgroupsPerDimension, std::min<uint32_t>(a.maxComputeWorkgroupsPerDimension, 65535));
  // WebGPU's defaults are the floor every conforming adapter offers.
  EXPECT_GE(d.maxStorageBufferBindingSize, 128ull << 20);
  EXPECT_GE(d.maxStorageBuffersPerShaderStage, 8u);
  const bool offersTimestamps =
      std::count(device.adapterFeatures().begin(), device.adapterFeatures().end(),
                 WGPUFeatureName_TimestampQuery) > 0;
  EXPECT_EQ(device.hasFeature(WGPUFeatureName_TimestampQuery), offersTimestamps);
}

TEST(Device, LimitOverTheAdapterFallsBackAndSaysSo) {
  gpu::DeviceOptions options = test::testDeviceOptions();
  // No adapter offers 2^62 bytes of storage binding.
  options.maxStorageBufferBindingSize = uint64_t{1} << 62;
  gpu::Device device = gpu::Device::create(options);
  EXPECT_EQ(device.limits().maxStorageBufferBindingSize, device.adapterLimits().maxStorageBufferBindingSize);
  const auto& notes = device.limitNotes();
  EXPECT_TRUE(std::any_of(notes.begin(), notes.end(), [](const std::string& n) {
    return n.find("maxStorageBufferBindingSize") != std::string::npos && n.find("adapter offers") != std::string::npos;
  }));
}

TEST(Device, DefaultLimitsOnlyGetsWebGpuDefaults) {
  gpu::DeviceOptions options = test::testDeviceOptions();
  options.defaultLimitsOnly = true;
  gpu::Device device = gpu::Device::create(options);
  EXPECT_EQ(device.limits().maxStorageBuffersPerShaderStage, 8u);
  EXPECT_EQ(device.limits().maxStorageBufferBindingSize, 128ull << 20);
}

TEST(Device, UnknownAdapterNameListsTheAdaptersFound) {
  gpu::DeviceOptions options;
  options.adapter = "no-such-adapter-xyz";
  try {
    gpu::Device::create(options);
    FAIL() << "expected NoAdapterError";
  } catch (const NoAdapterError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no-such-adapter-xyz"), std::string::npos) << what;
    EXPECT_NE(what.find("adapters found"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace rtwave
