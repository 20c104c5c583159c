#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave_gpu_tests_wgsl.h"
#include "test_device.h"

namespace rtwave {
namespace {

constexpr uint32_t kPoison = 0xDEADBEEFu;

// Runs scale_u32.wgsl over `count` elements and returns the output buffer's contents.
std::vector<uint32_t> scaleOnGpu(const gpu::Device& device, const std::vector<uint32_t>& input,
                                 uint32_t count) {
  using namespace gpu;
  const uint64_t bytes = input.size() * sizeof(uint32_t);
  Buffer params = Buffer::create(device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "params");
  Buffer in = Buffer::create(device, bytes, WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst, "input");
  Buffer out = Buffer::create(device, bytes,
                              WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst | WGPUBufferUsage_CopySrc, "output");
  const std::array<uint32_t, 4> p{count, 0, 0, 0};
  uploadArray<uint32_t>(device, params, p);
  uploadArray<uint32_t>(device, in, input);
  fillWords(device, out, kPoison);

  const BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform},
                              {1, WGPUBufferBindingType_ReadOnlyStorage},
                              {2, WGPUBufferBindingType_Storage}};
  BindGroupLayoutHandle layout = createBindGroupLayout(device, slots, "scale");
  ShaderModuleHandle module = createShaderModule(device, test_wgsl::scale_u32, "scale_u32.wgsl");
  WGPUBindGroupLayout layouts[] = {layout.get()};
  ComputePipelineHandle pipeline = createComputePipeline(device, module.get(), "main", layouts, "scale");
  const BufferBinding bindings[] = {{0, params.get()}, {1, in.get()}, {2, out.get()}};
  BindGroupHandle group = createBindGroup(device, layout.get(), bindings, "scale");

  const uint32_t groups = groupsFor(count, 256);
  const uint32_t maxX = device.limits().maxComputeWorkgroupsPerDimension;
  const uint32_t gx = std::min(groups, maxX), gy = groupsFor(groups, gx);
  CommandEncoder encoder(device, "scale");
  {
    ComputePass pass(encoder.get(), "scale");
    pass.pipeline(pipeline.get()).bindGroup(0, group.get()).dispatch(gx, gy);
  }
  device.submit(encoder.finish());
  return readArray<uint32_t>(device, out, input.size());
}

TEST(ComputeRoundTrip, MillionElementsWithPoisonedOutput) {
  gpu::Device device = test::makeTestDevice();
  constexpr uint32_t kCount = 1u << 20;
  std::vector<uint32_t> input(kCount);
  for (uint32_t i = 0; i < kCount; ++i) input[i] = i * 2654435761u;
  const std::vector<uint32_t> output = scaleOnGpu(device, input, kCount);
  size_t wrong = 0;
  for (uint32_t i = 0; i < kCount; ++i) {
    if (output[i] != input[i] * 3u + 1u) {
      if (++wrong <= 10) ADD_FAILURE() << "element " << i << ": got 0x" << std::hex << output[i] << ", want 0x"
                                       << input[i] * 3u + 1u;
    }
  }
  EXPECT_EQ(wrong, 0u);
  device.throwIfError();
}

// The poison is what makes the check above meaningful: elements the kernel skips keep it.
TEST(ComputeRoundTrip, UnwrittenElementsKeepThePoison) {
  gpu::Device device = test::makeTestDevice();
  std::vector<uint32_t> input(1000, 7u);
  const std::vector<uint32_t> output = scaleOnGpu(device, input, 600);
  for (uint32_t i = 0; i < 600; ++i) ASSERT_EQ(output[i], 22u) << "element " << i;
  for (uint32_t i = 600; i < 1000; ++i) ASSERT_EQ(output[i], kPoison) << "element " << i;
}

}  // namespace
}  // namespace rtwave
