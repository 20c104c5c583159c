// A GLFW window with a WebGPU surface (X11), and the copy of a
// renderer's resolved frame into it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"
#include "rtwave/image/display.h"
#include "rtwave/trace/frame_present.h"
#include "rtwave/trace/wavefront.h"

struct GLFWwindow;

namespace rtwave::cli {

class WindowSurface {
 public:
  // Opens a width x height window. Throws rtwave::Error when there is no display or no surface.
  WindowSurface(const gpu::Device& device, uint32_t width, uint32_t height, const std::string& title);
  ~WindowSurface();
  WindowSurface(const WindowSurface&) = delete;
  WindowSurface& operator=(const WindowSurface&) = delete;

  [[nodiscard]] GLFWwindow* window() const noexcept { return window_; }
  [[nodiscard]] bool shouldClose() const;
  void setTitle(const std::string& title);
  // Copies the renderer's last resolved frame into the surface and presents it: through `display`
  // (tone curve, exposure, sRGB) when given, for linear radiance; as it is otherwise.
  void present(const Renderer& renderer, const std::optional<DisplayTransform>& display);

 private:
  const gpu::Device& device_;
  GLFWwindow* window_ = nullptr;
  gpu::SurfaceHandle surface_;
  WGPUTextureFormat format_ = WGPUTextureFormat_Undefined;
  std::optional<FramePresenter> presenter_;
};

}  // namespace rtwave::cli
