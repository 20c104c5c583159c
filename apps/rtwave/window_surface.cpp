#include "window_surface.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

// GLFW's X11 accessors, declared here because <GLFW/glfw3native.h> needs the X11 development headers
// (Display* and Window are a pointer and an unsigned long in the ABI).
extern "C" void* glfwGetX11Display(void);
extern "C" unsigned long glfwGetX11Window(GLFWwindow* window);

#include <algorithm>

#include "gpu/strings.h"
#include "rtwave/error.h"

namespace rtwave::cli {

WindowSurface::WindowSurface(const gpu::Device& device, uint32_t width, uint32_t height, const std::string& title)
    : device_(device) {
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

  presenter_.emplace(device, width, height, format_);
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
  presenter_->present(renderer, display, texture.texture);
  wgpuSurfacePresent(surface_.get());
  wgpuTextureRelease(texture.texture);
}

}  // namespace rtwave::cli
