#include "rtwave/trace/frame_present.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gpu/commands.h"
#include "rtwave/error.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave_wgsl.h"

namespace rtwave {

namespace {

// Mirrors struct PresentParams in present.wgsl.
struct PresentParams {
  uint32_t width, tileFirst, tilePixels, rowWords;
  uint32_t swapRedBlue, frameWords, outputWord, tonemap;
  float exposureScale;
  uint32_t encode, pad[2];
};
static_assert(sizeof(PresentParams) == 48);

}  // namespace

FramePresenter::FramePresenter(const gpu::Device& device, uint32_t width, uint32_t height, WGPUTextureFormat format)
    : device_(device), width_(width), height_(height), rowWords_(((width * 4 + 255) / 256) * 64),
      bgra_(format == WGPUTextureFormat_BGRA8Unorm) {
  using namespace gpu;
  if (format != WGPUTextureFormat_BGRA8Unorm && format != WGPUTextureFormat_RGBA8Unorm)
    throw Error("FramePresenter: the target must be RGBA8Unorm or BGRA8Unorm");
  rows_ = Buffer::create(device, uint64_t(rowWords_) * 4 * height, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc, "present rows");
  const BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(PresentParams)},
                              {1, WGPUBufferBindingType_ReadOnlyStorage},
                              {2, WGPUBufferBindingType_Storage}};
  layout_ = createBindGroupLayout(device, slots, "present");
  module_ = createShaderModule(device, wgsl::present, "present.wgsl");
  const WGPUBindGroupLayout layouts[] = {layout_.get()};
  pipeline_ = createComputePipeline(device, module_.get(), "main", layouts, "present");
}

void FramePresenter::present(const Renderer& renderer, const std::optional<DisplayTransform>& display, WGPUTexture texture) {
  using namespace gpu;
  const auto tiles = renderer.frameTiles();
  std::vector<WGPUBuffer> frames;
  for (const auto& t : tiles) frames.push_back(t.frame);
  const bool displayChanged = display.has_value() != display_.has_value() ||
                              (display && (display->tonemap != display_->tonemap || display->exposureEv != display_->exposureEv));
  if (frames != tileFrames_ || displayChanged) {
    tileFrames_ = frames;
    display_ = display;
    groups_.clear();
    paramStride_ = std::max<uint32_t>(sizeof(PresentParams), device_.limits().minUniformBufferOffsetAlignment);
    params_ = Buffer::create(device_, uint64_t(paramStride_) * tiles.size(), WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst,
                             "present params");
    std::vector<std::byte> ring(params_.size());
    for (size_t t = 0; t < tiles.size(); ++t) {
      const PresentParams p{width_,
                            tiles[t].first,
                            tiles[t].pixels,
                            rowWords_,
                            bgra_ ? 1u : 0u,
                            kFrameWordsPerPixel,
                            kFrameOutputWord,
                            display ? uint32_t(display->tonemap) : 0u,
                            display ? std::exp2(display->exposureEv) : 1.0f,
                            display ? 1u : 0u,
                            {}};
      std::memcpy(ring.data() + t * paramStride_, &p, sizeof p);
      const BufferBinding bindings[] = {{0, params_.get(), 0, sizeof(PresentParams)}, {1, tiles[t].frame}, {2, rows_.get()}};
      groups_.push_back(createBindGroup(device_, layout_.get(), bindings, "present"));
    }
    upload(device_, params_, ring);
  }
  CommandEncoder encoder(device_, "present");
  for (size_t t = 0; t < tiles.size(); ++t) {
    ComputePass pass(encoder.get(), "present");
    const std::array<uint32_t, 2> grid = groupGrid(device_, tiles[t].pixels, 64);
    pass.pipeline(pipeline_.get()).bindGroup(0, groups_[t].get(), {uint32_t(t * paramStride_)}).dispatch(grid[0], grid[1]);
  }
  WGPUTexelCopyBufferInfo src{};
  src.buffer = rows_.get();
  src.layout.bytesPerRow = rowWords_ * 4;
  src.layout.rowsPerImage = height_;
  WGPUTexelCopyTextureInfo dst{};
  dst.texture = texture;
  dst.aspect = WGPUTextureAspect_All;
  const WGPUExtent3D size{width_, height_, 1};
  wgpuCommandEncoderCopyBufferToTexture(encoder.get(), &src, &dst, &size);
  device_.submit(encoder.finish());
}

}  // namespace rtwave
