// The AOV program (src/programs/aov.wgsl) run on a frame setup's scene, for `render --aov` and the
// denoiser's guides (render and view --denoise).
#pragma once

#include <vector>

#include "frame_setup.h"
#include "programs/builtin_programs.h"

namespace rtwave::cli {

// One renderer and one output buffer for every kind asked for. The output is bound per tile: a
// tile's 16 bytes per pixel fit a binding, since its rays (128) do.
class AovRenderer {
 public:
  // Throws rtwave::Error when the image's AOV buffer is over the device's maxBufferSize.
  AovRenderer(FrameSetup& s, const WavefrontProgram& program, StatusLine* status);

  // RGBA floats per pixel of `kind` at the scene's current pose and the setup's camera.
  std::vector<float> render(Aov kind);
  // The same into `target` (16 bytes a pixel), without leaving the GPU.
  void renderInto(Aov kind, const gpu::Buffer& target);

 private:
  void renderFrame(Aov kind);
  FrameSetup& s_;
  Renderer renderer_;
  gpu::Buffer params_, out_;
};

// The AOV program as the denoiser's guides need it, compiled for `s`'s device.
[[nodiscard]] std::unique_ptr<WavefrontProgram> compileAovProgram(const FrameSetup& s);

}  // namespace rtwave::cli
