#include "programs/aov_renderer.h"

#include <algorithm>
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

void AovRenderer::renderFrames(Aov kind, const Camera& camera, uint32_t samples) {
  if (samples > 1 && kind != Aov::Albedo) throw Error("AovRenderer: only the albedo AOV is averaged over samples");
  const uint32_t k[4] = {uint32_t(kind), samples, 0, 0};
  gpu::uploadArray<uint32_t>(device_, params_, k);
  // NaN: a pixel no stage wrote stays visible; an average's shares add up from 0.
  gpu::fillWords(device_, out_, samples > 1 ? 0u : 0x7FC00000u);
  renderer_.resetAccumulation();
  for (uint32_t s = 0; s < std::max(samples, 1u); ++s) renderer_.renderFrame(camera);
  renderer_.waitFrame();
}

std::vector<float> AovRenderer::render(Aov kind, const Camera& camera, uint32_t samples) {
  renderFrames(kind, camera, samples);
  return gpu::readArray<float>(device_, out_, size_t(width_) * height_ * 4);
}

void AovRenderer::renderInto(Aov kind, const Camera& camera, const gpu::Buffer& target, uint32_t samples) {
  renderFrames(kind, camera, samples);
  gpu::CommandEncoder encoder(device_, "aov copy");
  wgpuCommandEncoderCopyBufferToBuffer(encoder.get(), out_.get(), 0, target.get(), 0, uint64_t(width_) * height_ * 16);
  device_.submit(encoder.finish());
}

std::unique_ptr<WavefrontProgram> compileAovProgram(const gpu::Device& device) {
  return std::make_unique<WavefrontProgram>(device, ProgramDesc{std::string(aovProgramSource()), "aov.wgsl"});
}

GuidedDenoiser::GuidedDenoiser(const gpu::Device& device, GpuScene& scene, uint32_t width, uint32_t height,
                               uint64_t maxRayStateBytes, uint32_t albedoSamples, FrameFilters filters)
    : device_(device),
      program_(compileAovProgram(device)),
      aovs_(device, *program_, scene, width, height, maxRayStateBytes),
      denoiser_(device, width, height),
      albedoSamples_(albedoSamples),
      filters_(filters),
      temporal_(filters.temporal ? std::make_unique<TemporalAccumulator>(device, width, height) : nullptr) {}

std::vector<float> GuidedDenoiser::denoise(const std::vector<float>& rgba, const Camera& camera,
                                           const std::vector<float>& variance) {
  return denoiser_.denoise(rgba, aovs_.render(Aov::Albedo, camera, albedoSamples_), aovs_.render(Aov::Normal, camera), variance);
}

void GuidedDenoiser::denoiseInPlace(const Renderer& renderer, const Camera& camera, bool viewChanged, bool sceneMoves) {
  const bool fresh = viewChanged || !guided_;
  if (fresh) {
    if (filters_.spatial) aovs_.renderInto(Aov::Albedo, camera, denoiser_.albedo(), albedoSamples_);
    aovs_.renderInto(Aov::Normal, camera, denoiser_.normalDistance());
    guided_ = true;
  }
  gpu::CommandEncoder encoder(device_, "denoise");
  if (temporal_)
    temporal_->record(encoder.get(), renderer, camera, fresh, denoiser_.normalDistance(),
                      sceneMoves ? kMovingSceneHistory : kStillSceneHistory);
  if (filters_.spatial) denoiser_.record(encoder.get(), renderer.frameTiles());
  device_.submit(encoder.finish());
}

}  // namespace rtwave
