// The emit -> prep -> indirect round trip the wavefront pipeline builds on (SPEC §4): several rounds
// recorded in one submit, no readback in between, checked item by item against a CPU model.
#include <gtest/gtest.h>

#include <array>
#include <iostream>
#include <cstring>
#include <vector>

#include "rtwave/gpu/buffer.h"
#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave/error.h"
#include "rtwave_gpu_tests_wgsl.h"
#include "test_device.h"

namespace rtwave {
namespace {

using namespace gpu;

constexpr uint32_t kSeeds = 100000;
constexpr uint32_t kRounds = 6;
constexpr uint32_t kGroupSize = 64;  // GROUP_SIZE in emit_prep_consume.wgsl

// Mirrors hash() in emit_prep_consume.wgsl.
uint32_t hash(uint32_t x) {
  uint32_t h = x * 0x9E3779B1u;
  h ^= h >> 15u;
  h *= 0x85EBCA77u;
  h ^= h >> 13u;
  return h;
}

struct Expected {
  std::vector<uint32_t> visits;
  std::vector<uint32_t> liveCount;  // per round
};

Expected model() {
  Expected e{std::vector<uint32_t>(kSeeds, 0), {}};
  std::vector<uint32_t> live;
  for (uint32_t i = 0; i < kSeeds; ++i)
    if (hash(i) % 3u != 0u) live.push_back(i);
  for (uint32_t round = 0; round < kRounds; ++round) {
    e.liveCount.push_back(static_cast<uint32_t>(live.size()));
    std::vector<uint32_t> next;
    for (uint32_t item : live) {
      ++e.visits[item];
      if (hash(item ^ (round * 0x27D4EB2Fu)) % 4u != 0u) next.push_back(item);
    }
    live = std::move(next);
  }
  return e;
}

struct Wavefront {
  Buffer params, queues, counters, visits, args;
  BindGroupLayoutHandle paramsLayout, stateLayout, argsLayout;
  BindGroupHandle paramsGroup, stateGroup, argsGroup;
  ShaderModuleHandle module;
  ComputePipelineHandle seed, prep, consume;
  uint32_t paramStride = 256;

  // `consumeSeesArgs`: the consume pipeline's layout also holds the (writable) indirect-arguments group,
  // which WebGPU forbids for a dispatch that reads that buffer as INDIRECT.
  Wavefront(const Device& device, bool consumeSeesArgs) {
    paramStride = std::max<uint32_t>(16, device.limits().minUniformBufferOffsetAlignment);
    params = Buffer::create(device, uint64_t{paramStride} * kRounds, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst,
                            "params ring");
    queues = Buffer::create(device, uint64_t{2} * kSeeds * 4, WGPUBufferUsage_Storage, "queues");
    counters = Buffer::create(device, (2 + kRounds) * 4,
                              WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "counters");
    visits = Buffer::create(device, kSeeds * 4,
                            WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "visits");
    args = Buffer::create(device, 12, WGPUBufferUsage_Storage | WGPUBufferUsage_Indirect, "indirect args");

    std::vector<std::byte> ring(params.size());
    for (uint32_t r = 0; r < kRounds; ++r) {
      const std::array<uint32_t, 4> p{r, r % 2, kSeeds, kSeeds};
      std::memcpy(ring.data() + uint64_t{r} * paramStride, p.data(), sizeof p);
    }
    upload(device, params, ring);

    const BufferSlot paramsSlots[] = {{0, WGPUBufferBindingType_Uniform, true, 16}};
    const BufferSlot stateSlots[] = {{0}, {1}, {2}};
    const BufferSlot argsSlots[] = {{0}};
    paramsLayout = createBindGroupLayout(device, paramsSlots, "params");
    stateLayout = createBindGroupLayout(device, stateSlots, "state");
    argsLayout = createBindGroupLayout(device, argsSlots, "indirect args");
    const BufferBinding paramsBinding[] = {{0, params.get(), 0, 16}};
    const BufferBinding stateBindings[] = {{0, queues.get()}, {1, counters.get()}, {2, visits.get()}};
    const BufferBinding argsBinding[] = {{0, args.get()}};
    paramsGroup = createBindGroup(device, paramsLayout.get(), paramsBinding, "params");
    stateGroup = createBindGroup(device, stateLayout.get(), stateBindings, "state");
    argsGroup = createBindGroup(device, argsLayout.get(), argsBinding, "indirect args");

    module = createShaderModule(device, test_wgsl::emit_prep_consume, "emit_prep_consume.wgsl");
    const WGPUBindGroupLayout twoGroups[] = {paramsLayout.get(), stateLayout.get()};
    const WGPUBindGroupLayout threeGroups[] = {paramsLayout.get(), stateLayout.get(), argsLayout.get()};
    seed = createComputePipeline(device, module.get(), "seed", twoGroups, "seed");
    prep = createComputePipeline(device, module.get(), "prep", threeGroups, "prep");
    consume = consumeSeesArgs ? createComputePipeline(device, module.get(), "consume", threeGroups, "consume")
                              : createComputePipeline(device, module.get(), "consume", twoGroups, "consume");
  }

  // All rounds in one compute pass of one submit: the strictest case, since usage scopes are per dispatch.
  void record(WGPUCommandEncoder encoder) {
    wgpuCommandEncoderClearBuffer(encoder, counters.get(), 0, 8);  // the two live counters only
    ComputePass pass(encoder, "emit-prep-consume");
    pass.pipeline(seed.get()).bindGroup(0, paramsGroup.get(), {0}).bindGroup(1, stateGroup.get());
    pass.dispatch(groupsFor(kSeeds, kGroupSize));
    for (uint32_t r = 0; r < kRounds; ++r) {
      const uint32_t offset = r * paramStride;
      pass.pipeline(prep.get()).bindGroup(0, paramsGroup.get(), {offset}).bindGroup(2, argsGroup.get());
      pass.dispatch(1);
      pass.pipeline(consume.get()).bindGroup(0, paramsGroup.get(), {offset});
      pass.dispatchIndirect(args.get(), 0);
    }
  }
};

TEST(IndirectRoundTrip, ConsumerProcessesExactlyTheEmittedItems) {
  Device device = test::makeTestDevice();
  Wavefront wavefront(device, /*consumeSeesArgs=*/false);
  // The per-round log is poisoned (only prep writes it); visits accumulate from zero, so a consumer
  // that never ran, or ran on stale arguments, leaves a count that differs from the model.
  fillWords(device, wavefront.counters, 0xDEADBEEFu);
  fillWords(device, wavefront.visits, 0u);
  CommandEncoder encoder(device, "rounds");
  wavefront.record(encoder.get());
  device.submit(encoder.finish());
  device.waitIdle();  // throws on any validation error Dawn reported

  const Expected expected = model();
  const auto counters = readArray<uint32_t>(device, wavefront.counters, 2 + kRounds);
  for (uint32_t r = 0; r < kRounds; ++r)
    EXPECT_EQ(counters[2 + r], expected.liveCount[r]) << "live count of round " << r;
  EXPECT_GT(expected.liveCount.back(), 0u) << "the model should keep items alive through every round";
  EXPECT_LT(expected.liveCount.back(), expected.liveCount.front());

  const auto visits = readArray<uint32_t>(device, wavefront.visits, kSeeds);
  size_t wrong = 0;
  for (uint32_t i = 0; i < kSeeds; ++i)
    if (visits[i] != expected.visits[i] && ++wrong <= 10)
      ADD_FAILURE() << "item " << i << ": visited " << visits[i] << " times, want " << expected.visits[i];
  EXPECT_EQ(wrong, 0u);
}

// The negative control: with the indirect-arguments group in the consumer's layout, the buffer is
// writable storage and INDIRECT in one dispatch's usage scope, and Dawn must say so.
TEST(IndirectRoundTrip, ArgumentsBoundWritableInTheConsumerAreRejected) {
  Device device = test::makeTestDevice();
  Wavefront wavefront(device, /*consumeSeesArgs=*/true);
  CommandEncoder encoder(device, "rounds");
  wavefront.record(encoder.get());
  try {
    device.submit(encoder.finish());
    device.waitIdle();
    FAIL() << "Dawn accepted a dispatch that reads its writable bound buffer as INDIRECT";
  } catch (const GpuError& e) {
    std::cout << "Dawn said: " << e.what() << "\n";
    EXPECT_NE(std::string(e.what()).find("validation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rtwave
