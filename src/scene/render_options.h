// The rendering options that the command-line tool and the browser build share, under the CLI's
// names (--env, --env-intensity, --sun, --sun-angle, --exposure, ...), with one parser each: a value is
// checked the same way wherever it comes from, and refused with the same words.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <string_view>
#include <vector>

#include "rtwave/scene.h"

namespace rtwave {

// The numeric options and their ranges, one table for the tool and the browser.
struct NumberOption {
  std::string_view name;
  double lo, hi;
  bool integer;
};
inline constexpr NumberOption kNumberOptions[] = {
    {"--exposure", -64, 64, false},      {"--env-intensity", 0, 1e30, false}, {"--sun-angle", 0, 90, false},
    {"--aperture", 0, 1e6, false},       {"--focus-distance", 0, 1e9, false}, {"--max-depth", 1, 64, true},
    {"--spp", 1, 65536, true},           {"--gpu-timeout", 0, 1e6, false},    {"--ray-state-mb", 0, 1000000, true},
    {"--time", -1e6, 1e6, false},        {"--fps", 1e-3, 1e4, false},        {"--firefly-clamp", 0, 1e30, false},
};
// The entry of kNumberOptions named `name` (one of them: a programming error otherwise).
[[nodiscard]] const NumberOption& numberOption(std::string_view name);

// Why `text` is not a number (a whole one when `integer`), finite as a float, in [lo, hi]; nullopt
// when it is. NaN and infinities never pass; subnormals do.
// --shutter OPEN:CLOSE (SPEC §9): seconds from each frame's time, finite, |x| <= 10^6, OPEN <= CLOSE;
// throws rtwave::Error with the one-line reason.
std::pair<double, double> parseShutter(std::string_view text);

[[nodiscard]] std::optional<std::string> numberProblem(std::string_view text, double lo, double hi, bool integer = false);

// `text` as the option `name` of kNumberOptions takes it; throws rtwave::Error("<name>: <why>").
float parseNumberOption(std::string_view name, std::string_view text);

// "a,b,c" (or "a b c") -> the numbers; throws rtwave::Error naming the item that is not a finite number.
[[nodiscard]] std::vector<float> parseNumberList(std::string_view text);

// Whether an --env value is R,G,B (else it names an .hdr file).
[[nodiscard]] bool isEnvColor(std::string_view text);

// --env R,G,B: three non-negative finite numbers; throws rtwave::Error saying what it needs.
[[nodiscard]] Vec3 parseEnvColor(std::string_view text);

// --sun x,y,z[,r,g,b]: the direction towards the sun (unit) and, when given, its irradiance.
struct SunOption {
  Vec3 direction;
  std::optional<Vec3> color;
};
// nullopt for "off"; throws rtwave::Error saying what it needs.
[[nodiscard]] std::optional<SunOption> parseSun(std::string_view text);

// The lighting options as the tool takes them. Empty strings and negative numbers: the scene's own.
struct LightingOptions {
  std::string env;          // R,G,B or an .hdr file
  float envIntensity = 1;   // multiplies the environment
  std::string sun;          // off or x,y,z[,r,g,b]
  float sunAngle = -1;      // degrees
};

// Applies `o` to `scene`. With --env the environment replaces the scene's sky and ambient entirely;
// `map` is the decoded .hdr when `o.env` names one (the caller reads files; the browser has none).
// Throws rtwave::Error as the parsers do.
void applyLighting(const LightingOptions& o, Scene& scene, const EnvironmentMap* map = nullptr);

}  // namespace rtwave
