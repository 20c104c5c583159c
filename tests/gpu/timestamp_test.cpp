#include <gtest/gtest.h>

#include <array>
#include <iostream>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave/gpu/timestamps.h"
#include "rtwave_gpu_tests_wgsl.h"
#include "test_device.h"

namespace rtwave {
namespace {

using namespace gpu;

TEST(Timestamps, TwoPassesGiveOrderedNonZeroDurations) {
  Device device = test::makeTestDevice();
  PassTimer timer(device, 2);
  if (!timer.enabled()) GTEST_SKIP() << "the adapter does not offer timestamp-query";

  Buffer params = Buffer::create(device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "params");
  Buffer data = Buffer::create(device, 4096 * 4, WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst, "data");
  const std::array<uint32_t, 4> p{2000, 0, 0, 0};
  uploadArray<uint32_t>(device, params, p);
  fillWords(device, data, 0);
  const BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform}, {1, WGPUBufferBindingType_Storage}};
  BindGroupLayoutHandle layout = createBindGroupLayout(device, slots, "busy");
  ShaderModuleHandle module = createShaderModule(device, test_wgsl::busy_loop, "busy_loop.wgsl");
  const WGPUBindGroupLayout layouts[] = {layout.get()};
  ComputePipelineHandle pipeline = createComputePipeline(device, module.get(), "main", layouts, "busy");
  const BufferBinding bindings[] = {{0, params.get()}, {1, data.get()}};
  BindGroupHandle group = createBindGroup(device, layout.get(), bindings, "busy");

  std::optional<PassTimings> timings;
  for (uint64_t frame = 0; frame < 3; ++frame) {
    CommandEncoder encoder(device, "frame");
    for (uint32_t i = 0; i < 2; ++i) {
      ComputePass pass(encoder.get(), i == 0 ? "first" : "second", timer.pass(i));
      pass.pipeline(pipeline.get()).bindGroup(0, group.get()).dispatch(4096 / 64);
    }
    timer.endFrame(encoder.get(), 2, frame);
    device.submit(encoder.finish());
    timer.submitted();
    if (auto t = timer.poll()) timings = t;  // non-blocking: usually nothing yet
  }
  if (auto t = timer.flush()) timings = t;
  ASSERT_TRUE(timings.has_value());
  EXPECT_EQ(timings->frame, 2u) << "the newest frame's timings come last";
  ASSERT_EQ(timings->microseconds.size(), 2u);
  ASSERT_EQ(timings->nanoseconds.size(), 4u);
  const auto& ns = timings->nanoseconds;
  EXPECT_LT(ns[0], ns[1]) << "first pass: begin before end";
  EXPECT_LE(ns[1], ns[2]) << "the second pass begins after the first ends";
  EXPECT_LT(ns[2], ns[3]) << "second pass: begin before end";
  std::cout << "pass durations: " << timings->microseconds[0] << " us, " << timings->microseconds[1] << " us\n";
  EXPECT_GT(timings->microseconds[0], 0.0);
  EXPECT_GT(timings->microseconds[1], 0.0);
  EXPECT_EQ(timer.droppedFrames(), 0u);
}

}  // namespace
}  // namespace rtwave
