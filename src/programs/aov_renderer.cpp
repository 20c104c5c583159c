#include "programs/aov_renderer.h"

#include <string>

#include "gpu/commands.h"
#include "rtwave/error.h"

namespace rtwave {

AovRenderer::AovRenderer(const gpu::Device& device, const WavefrontProgram& program, GpuScene& scene, uint32_t width,
                         uint32_t height, uint64_t maxRayStateBytes)
    : device_(device), width_(width), height_(height), renderer_(device, program, scene, {width, height, 1, 0, maxRayStateBytes}) {
  const uint64_t bytes = uint64_t(width) * height * 16;
  if (bytes > device.limits().maxBufferSize)
    throw Error("an AOV at " + std::to_string(width) + "x" + std::to_string(height) + " needs a buffer of " + std::to_string(bytes) +
                " bytes, over the device's maxBufferSize " + std::to_string(device.limits().maxBufferSize));
  params_ = gpu::Buffer::create(device, 16, WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "aov kind");
  out_ = gpu::Buffer::create(device, bytes, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst, "aov");
  renderer_.setUserBuffer(0, params_.get());
  renderer_.setUserBufferPerPixel(1, out_.get(), 16);
}

void AovRenderer::renderFrame(Aov kind, const Camera& camera) {
  const uint32_t k[4] = {uint32_t(kind), 0, 0, 0};
  gpu::uploadArray<uint32_t>(device_, params_, k);
  gpu::fillWords(device_, out_, 0x7FC00000u);  // NaN: a pixel no stage wrote stays visible
  renderer_.resetAccumulation();
  renderer_.renderFrame(camera);
  renderer_.waitFrame();
}

std::vector<float> AovRenderer::render(Aov kind, const Camera& camera) {
  renderFrame(kind, camera);
  return gpu::readArray<float>(device_, out_, size_t(width_) * height_ * 4);
}

void AovRenderer::renderInto(Aov kind, const Camera& camera, const gpu::Buffer& target) {
  renderFrame(kind, camera);
  gpu::CommandEncoder encoder(device_, "aov copy");
  wgpuCommandEncoderCopyBufferToBuffer(encoder.get(), out_.get(), 0, target.get(), 0, uint64_t(width_) * height_ * 16);
  device_.submit(encoder.finish());
}

std::unique_ptr<WavefrontProgram> compileAovProgram(const gpu::Device& device) {
  return std::make_unique<WavefrontProgram>(device, ProgramDesc{std::string(aovProgramSource()), "aov.wgsl"});
}

GuidedDenoiser::GuidedDenoiser(const gpu::Device& device, GpuScene& scene, uint32_t width, uint32_t height,
                               uint64_t maxRayStateBytes)
    : device_(device),
      program_(compileAovProgram(device)),
      aovs_(device, *program_, scene, width, height, maxRayStateBytes),
      denoiser_(device, width, height) {}

std::vector<float> GuidedDenoiser::denoise(const std::vector<float>& rgba, const Camera& camera) {
  return denoiser_.denoise(rgba, aovs_.render(Aov::Albedo, camera), aovs_.render(Aov::Normal, camera));
}

void GuidedDenoiser::denoiseInPlace(const Renderer& renderer, const Camera& camera, bool viewChanged) {
  if (viewChanged || !guided_) {
    aovs_.renderInto(Aov::Albedo, camera, denoiser_.albedo());
    aovs_.renderInto(Aov::Normal, camera, denoiser_.normalDistance());
    guided_ = true;
  }
  gpu::CommandEncoder encoder(device_, "denoise");
  denoiser_.record(encoder.get(), renderer.frameTiles());
  device_.submit(encoder.finish());
}

}  // namespace rtwave
