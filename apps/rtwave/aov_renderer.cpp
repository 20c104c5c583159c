#include "aov_renderer.h"

#include <memory>
#include <string>

#include "gpu/commands.h"

namespace rtwave::cli {

AovRenderer::AovRenderer(FrameSetup& s, const WavefrontProgram& program, StatusLine* status)
    : s_(s), renderer_(s.device, program, *s.gpuScene, s.target(1)) {
  const uint64_t bytes = uint64_t(s.width) * s.height * 16;
  if (bytes > s.device.limits().maxBufferSize)
    throw Error("an AOV at " + std::to_string(s.width) + "x" + std::to_string(s.height) + " needs a buffer of " + std::to_string(bytes) +
                " bytes, over the device's maxBufferSize " + std::to_string(s.device.limits().maxBufferSize));
  params_ = gpu::Buffer::create(s.device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "aov kind");
  out_ = gpu::Buffer::create(s.device, bytes, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "aov");
  renderer_.setUserBuffer(0, params_.get());
  renderer_.setUserBufferPerPixel(1, out_.get(), 16);
  if (status != nullptr) showStageProgress(renderer_, *status);
}

void AovRenderer::renderFrame(Aov kind) {
  const uint32_t k[4] = {uint32_t(kind), 0, 0, 0};
  gpu::uploadArray<uint32_t>(s_.device, params_, k);
  gpu::fillWords(s_.device, out_, 0x7FC00000u);  // NaN: a pixel no stage wrote stays visible
  renderer_.resetAccumulation();
  renderer_.renderFrame(s_.camera);
  renderer_.waitFrame();
}

std::vector<float> AovRenderer::render(Aov kind) {
  renderFrame(kind);
  return gpu::readArray<float>(s_.device, out_, size_t(s_.width) * s_.height * 4);
}

void AovRenderer::renderInto(Aov kind, const gpu::Buffer& target) {
  renderFrame(kind);
  gpu::CommandEncoder encoder(s_.device, "aov copy");
  wgpuCommandEncoderCopyBufferToBuffer(encoder.get(), out_.get(), 0, target.get(), 0, uint64_t(s_.width) * s_.height * 16);
  s_.device.submit(encoder.finish());
}

std::unique_ptr<WavefrontProgram> compileAovProgram(const FrameSetup& s) {
  return std::make_unique<WavefrontProgram>(s.device, ProgramDesc{std::string(aovProgramSource()), "aov.wgsl"});
}

}  // namespace rtwave::cli
