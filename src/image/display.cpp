#include "rtwave/image/display.h"

#include <algorithm>
#include <cmath>

namespace rtwave {

std::optional<Tonemap> parseTonemap(std::string_view name) {
  if (name == "none") return Tonemap::None;
  if (name == "reinhard") return Tonemap::Reinhard;
  if (name == "aces") return Tonemap::Aces;
  if (name == "agx") return Tonemap::Agx;
  return std::nullopt;
}

std::string_view tonemapName(Tonemap tonemap) {
  switch (tonemap) {
    case Tonemap::None: return "none";
    case Tonemap::Reinhard: return "reinhard";
    case Tonemap::Aces: return "aces";
    case Tonemap::Agx: return "agx";
  }
  return "none";
}

namespace {

float clamp01(float v) { return std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 1.0f); }

float acesCurve(float x) { return (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f); }

// Columns of AgX's inset and outset matrices (Rec.709 primaries).
constexpr float kAgxInset[3][3] = {{0.842479062253094f, 0.0423282422610123f, 0.0423756549057051f},
                                   {0.0784335999999992f, 0.878468636469772f, 0.0784336f},
                                   {0.0792237451477643f, 0.0791661274605434f, 0.879142973793104f}};
constexpr float kAgxOutset[3][3] = {{1.19687900512017f, -0.0528968517574562f, -0.0529716355144438f},
                                    {-0.0980208811401368f, 1.15190312990417f, -0.0980434501171241f},
                                    {-0.0990297440797205f, -0.0989611768448433f, 1.15107367264116f}};

Vec3 byColumns(const float m[3][3], Vec3 v) {
  return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z, m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
          m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
}

Vec3 agx(Vec3 c) {
  constexpr float minEv = -12.47393f, maxEv = 4.026069f;
  Vec3 v = byColumns(kAgxInset, c);
  float* ch[3] = {&v.x, &v.y, &v.z};
  for (float* x : ch) {
    const float e = std::clamp(std::log2(std::max(*x, 1e-10f)), minEv, maxEv);
    const float t = (e - minEv) / (maxEv - minEv);
    const float t2 = t * t, t4 = t2 * t2;
    *x = 15.5f * t4 * t2 - 40.14f * t4 * t + 31.96f * t4 - 6.868f * t2 * t + 0.4298f * t2 + 0.1191f * t - 0.00232f;
  }
  v = byColumns(kAgxOutset, v);
  // The curve's output is display-encoded with a 2.2 power; back to linear for the sRGB encoding.
  return {std::pow(clamp01(v.x), 2.2f), std::pow(clamp01(v.y), 2.2f), std::pow(clamp01(v.z), 2.2f)};
}

}  // namespace

Vec3 applyTonemap(Vec3 c, Tonemap tonemap) {
  c = {std::isnan(c.x) ? 0.0f : std::max(c.x, 0.0f), std::isnan(c.y) ? 0.0f : std::max(c.y, 0.0f),
       std::isnan(c.z) ? 0.0f : std::max(c.z, 0.0f)};
  switch (tonemap) {
    case Tonemap::None: break;
    case Tonemap::Reinhard: c = {c.x / (1 + c.x), c.y / (1 + c.y), c.z / (1 + c.z)}; break;
    case Tonemap::Aces: c = {acesCurve(c.x), acesCurve(c.y), acesCurve(c.z)}; break;
    case Tonemap::Agx: c = agx(c); break;
  }
  return {clamp01(c.x), clamp01(c.y), clamp01(c.z)};
}

float srgbEncode(float v) {
  v = clamp01(v);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

std::vector<uint8_t> toDisplayRgba8(const std::vector<float>& rgba, const DisplayTransform& transform) {
  std::vector<uint8_t> out(rgba.size());
  const float scale = std::exp2(transform.exposureEv);
  for (size_t i = 0; i + 3 < rgba.size(); i += 4) {
    const Vec3 c = applyTonemap(Vec3{rgba[i], rgba[i + 1], rgba[i + 2]} * scale, transform.tonemap);
    out[i] = uint8_t(std::lround(srgbEncode(c.x) * 255.0f));
    out[i + 1] = uint8_t(std::lround(srgbEncode(c.y) * 255.0f));
    out[i + 2] = uint8_t(std::lround(srgbEncode(c.z) * 255.0f));
    out[i + 3] = uint8_t(std::lround(clamp01(rgba[i + 3]) * 255.0f));
  }
  return out;
}

std::vector<uint8_t> toRgba8(const std::vector<float>& rgba) {
  std::vector<uint8_t> out(rgba.size());
  for (size_t i = 0; i < rgba.size(); ++i) {
    const float v = rgba[i];
    out[i] = uint8_t(std::lround((v > 0 ? (v < 1 ? v : 1.0f) : 0.0f) * 255.0f));
  }
  return out;
}

}  // namespace rtwave
