#include "window_surface.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

// GLFW's X11 accessors, declared here because <GLFW/glfw3native.h> needs the X11 development headers
// (Display* and Window are a pointer and an unsigned long in the ABI).
extern "C" void* glfwGetX11Display(void);
extern "C" unsigned long glfwGetX11Window(GLFWwindow* window);

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "gpu/strings.h"
#include "rtwave/error.h"
#include "rtwave_cli_wgsl.h"

namespace rtwave::cli {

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

WindowSurface::WindowSurface(const gpu::Device& device, uint32_t width, uint32_t height, const std::string& title)
    : device_(device), width_(width), height_(height), rowWords_(((width * 4 + 255) / 256) * 64) {
  using namespace gpu;
  if (!glfwInit())
    throw Error("cannot open a window: no display (set DISPLAY, or run under xvfb-run from the Debian package xvfb)");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
  if (window_ == nullptr) {
    glfwTerminate();
    throw Error("cannot open a " + std::to_string(width) + "x" + std::to_string(height) + " window");
  }
  WGPUSurfaceDescriptor desc{};
  desc.label = toView("rtwave view");
  // Debian's GLFW 3.3 is built for X11 (Wayland sessions run it through Xwayland).
  WGPUSurfaceSourceXlibWindow xlib{};
  xlib.chain.sType = WGPUSType_SurfaceSourceXlibWindow;
  xlib.display = glfwGetX11Display();
  xlib.window = glfwGetX11Window(window_);
  desc.nextInChain = &xlib.chain;
  surface_ = device.scoped("creating the window surface",
                           [&] { return SurfaceHandle(wgpuInstanceCreateSurface(device.instance(), &desc)); });
  if (!surface_) throw Error("the WebGPU implementation could not create a surface for the window");

  WGPUSurfaceCapabilities caps{};
  if (wgpuSurfaceGetCapabilities(surface_.get(), device.adapter(), &caps) != WGPUStatus_Success)
    throw Error("the adapter (" + device.adapterInfo().name() + ") cannot present to this window");
  const bool copyDst = (caps.usages & WGPUTextureUsage_CopyDst) != 0;
  for (WGPUTextureFormat f : {WGPUTextureFormat_BGRA8Unorm, WGPUTextureFormat_RGBA8Unorm})
    if (format_ == WGPUTextureFormat_Undefined && std::find(caps.formats, caps.formats + caps.formatCount, f) != caps.formats + caps.formatCount)
      format_ = f;
  wgpuSurfaceCapabilitiesFreeMembers(caps);
  if (!copyDst || format_ == WGPUTextureFormat_Undefined)
    throw Error("the window surface offers no copyable 8-bit RGBA/BGRA format");
  WGPUSurfaceConfiguration config{};
  config.device = device.get();
  config.format = format_;
  config.usage = WGPUTextureUsage_CopyDst;
  config.width = width;
  config.height = height;
  config.alphaMode = WGPUCompositeAlphaMode_Auto;
  config.presentMode = WGPUPresentMode_Fifo;
  device.scoped("configuring the window surface", [&] {
    wgpuSurfaceConfigure(surface_.get(), &config);
    return 0;
  });

  rows_ = Buffer::create(device, uint64_t(rowWords_) * 4 * height, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc, "present rows");
  const BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(PresentParams)},
                              {1, WGPUBufferBindingType_ReadOnlyStorage},
                              {2, WGPUBufferBindingType_Storage}};
  layout_ = createBindGroupLayout(device, slots, "present");
  module_ = createShaderModule(device, wgsl::present, "present.wgsl");
  const WGPUBindGroupLayout layouts[] = {layout_.get()};
  pipeline_ = createComputePipeline(device, module_.get(), "main", layouts, "present");
}

WindowSurface::~WindowSurface() {
  // Presents still queued must reach the window before it goes (lavapipe presents with XPutImage).
  try {
    device_.waitIdle();
  } catch (...) {
  }
  if (surface_) wgpuSurfaceUnconfigure(surface_.get());
  surface_.reset();
  try {
    device_.waitIdle();
  } catch (...) {
  }
  if (window_ != nullptr) glfwDestroyWindow(window_);
  glfwTerminate();
}

bool WindowSurface::shouldClose() const { return glfwWindowShouldClose(window_) != 0; }

void WindowSurface::setTitle(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

void WindowSurface::present(const Renderer& renderer, const std::optional<DisplayTransform>& display) {
  using namespace gpu;
  WGPUSurfaceTexture texture{};
  wgpuSurfaceGetCurrentTexture(surface_.get(), &texture);
  if (texture.status != WGPUSurfaceGetCurrentTextureStatus_SuccessOptimal &&
      texture.status != WGPUSurfaceGetCurrentTextureStatus_SuccessSuboptimal) {
    if (texture.texture != nullptr) wgpuTextureRelease(texture.texture);
    return;  // minimised or being resized: skip this frame
  }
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
                            format_ == WGPUTextureFormat_BGRA8Unorm ? 1u : 0u,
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
    const uint32_t g = groupsFor(tiles[t].pixels, 64), gx = std::min(g, device_.limits().maxComputeWorkgroupsPerDimension);
    pass.pipeline(pipeline_.get()).bindGroup(0, groups_[t].get(), {uint32_t(t * paramStride_)}).dispatch(gx, groupsFor(g, gx));
  }
  WGPUTexelCopyBufferInfo src{};
  src.buffer = rows_.get();
  src.layout.bytesPerRow = rowWords_ * 4;
  src.layout.rowsPerImage = height_;
  WGPUTexelCopyTextureInfo dst{};
  dst.texture = texture.texture;
  dst.aspect = WGPUTextureAspect_All;
  const WGPUExtent3D size{width_, height_, 1};
  wgpuCommandEncoderCopyBufferToTexture(encoder.get(), &src, &dst, &size);
  device_.submit(encoder.finish());
  wgpuSurfacePresent(surface_.get());
  wgpuTextureRelease(texture.texture);
}

}  // namespace rtwave::cli
