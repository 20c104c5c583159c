// libFuzzer harness: a scene file from bytes, then everything built from it on the CPU (every
// BLAS, the TLAS). Any crash, sanitizer report, leak or runaway allocation is a finding; a
// SceneError (or any rtwave::Error, such as a BLAS too deep) is the expected answer to bad input.
//
// RTWAVE_FUZZ_FORMAT selects the loader: 1 glTF (JSON or GLB, told apart by the magic), 2 OBJ (the
// bytes up to the first NUL are the OBJ, the rest its MTL).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "rtwave/accel/scene_accel.h"
#include "rtwave/error.h"
#include "rtwave/loaders.h"

#ifndef RTWAVE_FUZZ_FORMAT
#error "RTWAVE_FUZZ_FORMAT is set by CMakeLists.txt"
#endif

namespace {

rtwave::Scene load(const uint8_t* data, size_t size) {
#if RTWAVE_FUZZ_FORMAT == 1
  return rtwave::loadGltfFromMemory({data, size}, "fuzz.gltf");
#else
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const size_t split = bytes.find('\0');
  return rtwave::loadObjFromMemory(bytes.substr(0, split),
                                   split == std::string_view::npos ? std::string_view{} : bytes.substr(split + 1), "fuzz.obj");
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    rtwave::Scene scene = load(data, size);
    // What moves is posed as `render --time` poses it: mid-animation and far past its end.
    if (scene.animation.moves())
      for (double t : {0.37, 1e6}) rtwave::poseScene(scene, t);
    const rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);
    (void)accel;
  } catch (const rtwave::Error&) {
  }
  return 0;
}
