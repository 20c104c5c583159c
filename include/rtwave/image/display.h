// The display transform of `.png` output and the viewer: exposure, a tone curve, then sRGB encoding.
// Linear outputs (.pfm, .exr) and AOVs never go through it. present.wgsl (src/trace, FramePresenter) is its GPU twin.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "rtwave/math.h"

namespace rtwave {

enum class Tonemap : uint32_t {
  None = 0,      // clamp to [0, 1]
  Reinhard = 1,  // c / (1 + c) per channel
  Aces = 2,      // Narkowicz's fit of the ACES filmic curve
  Agx = 3,       // AgX (Troy Sobotka), in Wrensch's polynomial fit
};
// The name parseTonemap reads ("agx").
[[nodiscard]] std::string_view tonemapName(Tonemap tonemap);
[[nodiscard]] std::optional<Tonemap> parseTonemap(std::string_view name);

struct DisplayTransform {
  Tonemap tonemap = Tonemap::None;
  float exposureEv = 0.0f;  // radiance is scaled by 2^exposureEv first
};

// Linear radiance to display-referred linear [0, 1] (before sRGB encoding).
[[nodiscard]] Vec3 applyTonemap(Vec3 linear, Tonemap tonemap);
// The sRGB transfer function (IEC 61966-2-1) of a value in [0, 1].
[[nodiscard]] float srgbEncode(float linear);
// Linear float RGBA to sRGB-encoded RGBA8 through `transform`; alpha is clamped, not encoded.
[[nodiscard]] std::vector<uint8_t> toDisplayRgba8(const std::vector<float>& rgba, const DisplayTransform& transform);

// Float RGBA (as Renderer::readImage returns) to RGBA8, clamped to [0, 1], unencoded: for programs
// whose resolve stage writes display values. Linear radiance goes through toDisplayRgba8.
std::vector<uint8_t> toRgba8(const std::vector<float>& rgba);

}  // namespace rtwave
