#include "scene/render_options.h"

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "rtwave/error.h"

namespace rtwave {

namespace {

// One number as the user typed it: %g, so 1.7 prints as 1.7.
std::string shortNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// The whole of `item` as a finite float (subnormals included), or why not.
std::optional<float> parseFloat(std::string_view item, std::string& why) {
  const std::string text(item);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || std::isspace(static_cast<unsigned char>(text[0]))) {
    why = "\"" + text + "\" is not a number";
    return std::nullopt;
  }
  if (!std::isfinite(v) || std::fabs(v) > double(std::numeric_limits<float>::max())) {
    why = "\"" + text + "\" is not a finite number (floats reach " + shortNumber(std::numeric_limits<float>::max()) + ")";
    return std::nullopt;
  }
  return float(v);
}

// `v` scaled to unit length; exact for directions too small or large to square in floats.
Vec3 unitDirection(Vec3 v) {
  const float largest = std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
  return normalize(v * (1.0f / largest));
}

}  // namespace

std::optional<std::string> numberProblem(std::string_view text, double lo, double hi, bool integer) {
  std::string why;
  if (!parseFloat(text, why)) return why;
  const double exact = std::strtod(std::string(text).c_str(), nullptr);
  if (integer && exact != std::floor(exact)) return "\"" + std::string(text) + "\" is not a whole number";
  if (exact < lo || exact > hi) return shortNumber(exact) + " is not in [" + shortNumber(lo) + ", " + shortNumber(hi) + "]";
  return std::nullopt;
}

const NumberOption& numberOption(std::string_view name) {
  for (const NumberOption& o : kNumberOptions)
    if (o.name == name) return o;
  assert(false && "not one of kNumberOptions");
  return kNumberOptions[0];
}

float parseNumberOption(std::string_view name, std::string_view text) {
  const NumberOption& o = numberOption(name);
  if (const std::optional<std::string> why = numberProblem(text, o.lo, o.hi, o.integer)) throw Error(std::string(name) + ": " + *why);
  return float(std::strtod(std::string(text).c_str(), nullptr));
}

std::pair<double, double> parseShutter(std::string_view text) {
  const size_t colon = text.find(':');
  const std::string a(text.substr(0, colon)), b(colon == std::string_view::npos ? "" : text.substr(colon + 1));
  if (colon == std::string_view::npos || numberProblem(a, -1e6, 1e6) || numberProblem(b, -1e6, 1e6) ||
      !(std::strtod(a.c_str(), nullptr) <= std::strtod(b.c_str(), nullptr)))
    throw Error("\"" + std::string(text) + "\" is not OPEN:CLOSE (seconds from the frame's time, finite, |x| <= 10^6, "
                "OPEN <= CLOSE), e.g. 0:0.02 or -0.01:0.01");
  return {std::strtod(a.c_str(), nullptr), std::strtod(b.c_str(), nullptr)};
}

std::vector<float> parseNumberList(std::string_view text) {
  std::vector<float> v;
  std::string item;
  auto flush = [&] {
    if (item.empty()) return;  // ", " and repeated spaces
    std::string why;
    const std::optional<float> f = parseFloat(item, why);
    if (!f) throw Error(why);
    v.push_back(*f);
    item.clear();
  };
  for (char c : text) {
    if (c == ',' || c == ' ' || c == '\t') flush();
    else item.push_back(c);
  }
  flush();
  return v;
}

bool isEnvColor(std::string_view text) {
  return !text.empty() && text.find_first_not_of("0123456789+-.,eE \t") == std::string_view::npos;
}

Vec3 parseEnvColor(std::string_view text) {
  const std::vector<float> c = parseNumberList(text);
  if (c.size() != 3 || c[0] < 0 || c[1] < 0 || c[2] < 0)
    throw Error("needs R,G,B (three non-negative numbers, linear radiance) or an .hdr file");
  return {c[0], c[1], c[2]};
}

std::optional<SunOption> parseSun(std::string_view text) {
  if (text == "off") return std::nullopt;
  const std::vector<float> v = parseNumberList(text);
  if (v.size() != 3 && v.size() != 6)
    throw Error("needs off, x,y,z (the direction towards the sun) or x,y,z,r,g,b (and its irradiance)");
  const Vec3 d{v[0], v[1], v[2]};
  if (d.x == 0 && d.y == 0 && d.z == 0) throw Error("the direction is zero");
  SunOption sun;
  sun.direction = unitDirection(d);
  if (v.size() == 6) {
    if (v[3] < 0 || v[4] < 0 || v[5] < 0) throw Error("the colour must not be negative");
    sun.color = Vec3{v[3], v[4], v[5]};
  }
  return sun;
}

void applyLighting(const LightingOptions& o, Scene& scene, const EnvironmentMap* map) {
  if (!o.env.empty()) {
    Environment env;
    if (isEnvColor(o.env)) {
      env.color = parseEnvColor(o.env);
    } else {
      if (map == nullptr) throw Error("--env " + o.env + ": an .hdr environment needs the file's texels");
      env.map = *map;
      env.color = {1, 1, 1};
    }
    scene.environment = std::move(env);
  }
  if (!(o.envIntensity >= 0 && std::isfinite(o.envIntensity))) throw Error("--env-intensity: must be a finite number >= 0");
  scene.environment.intensity *= o.envIntensity;
  if (o.sunAngle >= 0) scene.sun.angularDiameterDegrees = std::min(o.sunAngle, 90.0f);
  if (!o.sun.empty()) {
    if (const std::optional<SunOption> sun = parseSun(o.sun)) {
      scene.sun.enabled = true;
      scene.sun.direction = sun->direction;
      if (sun->color) scene.sun.color = *sun->color;
    } else {
      scene.sun.enabled = false;
    }
  }
}

}  // namespace rtwave
