#include "materials/albedo_tables.h"

#include <algorithm>
#include <cmath>

#include "materials/microfacet.h"

namespace rtwave::albedo {

using namespace microfacet;

namespace {

Vec3 viewAt(float mu) {
  return {std::sqrt(std::max(0.0f, 1 - mu * mu)), 0, mu};
}

// G2 / G1(v) with the height-correlated Smith term: what a visible-normal sample is weighed by.
float maskingWeight(float alpha, float nv, float nl) {
  const float lv = smithLambda(alpha, nv);
  return (1 + lv) / (1 + lv + smithLambda(alpha, std::abs(nl)));
}

template <class Weight>
double visibleNormalMean(float mu, float roughness, int n, Weight weight) {
  const float alpha = ggxAlpha(roughness);
  const Vec3 v = viewAt(std::max(mu, kMinMu));
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) sum += weight(v, sampleVisibleNormal(alpha, v, (i + 0.5f) / n, (j + 0.5f) / n), alpha);
  return sum / (double(n) * n);
}

Vec3 reflect(Vec3 v, Vec3 m) {
  return m * (2 * dot(v, m)) - v;
}

}  // namespace

double ggxAlbedo(float mu, float roughness, int n) {
  return visibleNormalMean(mu, roughness, n, [](Vec3 v, Vec3 m, float alpha) {
    const Vec3 l = reflect(v, m);
    return l.z > 0 ? maskingWeight(alpha, v.z, l.z) : 0.0f;
  });
}

double ggxSchlickAlbedo(float mu, float roughness, int n) {
  return visibleNormalMean(mu, roughness, n, [](Vec3 v, Vec3 m, float alpha) {
    const Vec3 l = reflect(v, m);
    const float c = 1 - std::clamp(dot(v, m), 0.0f, 1.0f);
    return l.z > 0 ? c * c * c * c * c * maskingWeight(alpha, v.z, l.z) : 0.0f;
  });
}

double glassAlbedo(float mu, float roughness, float eta, int n) {
  return visibleNormalMean(mu, roughness, n, [eta](Vec3 v, Vec3 m, float alpha) {
    const float c = dot(v, m);
    if (c <= 0) return 0.0f;
    const float f = dielectricFresnel(c, eta);
    const Vec3 l = reflect(v, m);
    float w = l.z > 0 ? f * maskingWeight(alpha, v.z, l.z) : 0.0f;
    if (f < 1) {
      const float cosT = std::sqrt(std::max(0.0f, 1 - (1 - c * c) / (eta * eta)));
      const Vec3 t = m * (c / eta - cosT) - v / eta;
      if (t.z < 0) w += (1 - f) * maskingWeight(alpha, v.z, t.z);
    }
    return w;
  });
}

double sheenAlbedo(float mu, float roughness, int n) {
  const float alpha = std::max(roughness * roughness, kMinSheenAlpha);
  const Vec3 v = viewAt(std::max(mu, kMinMu));
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const float cl = (i + 0.5f) / n, sl = std::sqrt(1 - cl * cl);
    for (int j = 0; j < n; ++j) {
      const float phi = 2 * kPi * (j + 0.5f) / n;
      const Vec3 l{sl * std::cos(phi), sl * std::sin(phi), cl};
      const Vec3 h = normalize(v + l);
      sum += double(sheenD(alpha, h.z) * sheenVisibility(alpha, v.z, cl) * cl);
    }
  }
  return sum * (2 * kPi) / (double(n) * n);
}

float nodeMu(uint32_t i, uint32_t size) {
  return std::max(float(i) / float(size - 1), kMinMu);
}

float nodeIor(uint32_t k) {
  const float t = float(k) / float(kSize3d - 1);
  return (1 + t / 2) / (1 - t / 2);
}

void computeTables(float* out, int n2d, int n3d) {
  for (uint32_t r = 0; r < kSize2d; ++r)
    for (uint32_t i = 0; i < kSize2d; ++i) {
      const float mu = nodeMu(i, kSize2d), roughness = float(r) / float(kSize2d - 1);
      out[kGgx + r * kSize2d + i] = float(ggxAlbedo(mu, roughness, n2d));
      out[kGgxSchlick + r * kSize2d + i] = float(ggxSchlickAlbedo(mu, roughness, n2d));
      out[kSheen + r * kSize2d + i] = float(sheenAlbedo(mu, roughness, n2d));
    }
  for (uint32_t k = 0; k < kSize3d; ++k)
    for (uint32_t r = 0; r < kSize3d; ++r)
      for (uint32_t i = 0; i < kSize3d; ++i) {
        const float mu = nodeMu(i, kSize3d), roughness = float(r) / float(kSize3d - 1), ior = nodeIor(k);
        const uint32_t at = (k * kSize3d + r) * kSize3d + i;
        // ior 1 is no interface at all: everything passes, unweighed.
        out[kGlassEnter + at] = k == 0 ? 1.0f : float(glassAlbedo(mu, roughness, ior, n3d));
        out[kGlassExit + at] = k == 0 ? 1.0f : float(glassAlbedo(mu, roughness, 1 / ior, n3d));
      }
}

float lookup2d(uint32_t table, float mu, float roughness) {
  const std::span<const float> t = tables();
  const float n = float(kSize2d - 1);
  const float px = std::clamp(mu, 0.0f, 1.0f) * n, py = std::clamp(roughness, 0.0f, 1.0f) * n;
  const uint32_t ix = std::min(uint32_t(px), kSize2d - 2), iy = std::min(uint32_t(py), kSize2d - 2);
  const float fx = px - float(ix), fy = py - float(iy);
  const uint32_t r0 = table + iy * kSize2d + ix, r1 = r0 + kSize2d;
  const auto mix = [](float a, float b, float f) { return a + (b - a) * f; };
  return mix(mix(t[r0], t[r0 + 1], fx), mix(t[r1], t[r1 + 1], fx), fy);
}

float lookupGlass(float mu, float roughness, float eta) {
  const std::span<const float> t = tables();
  const float ior = eta >= 1 ? eta : 1 / eta;
  const uint32_t table = eta >= 1 ? kGlassEnter : kGlassExit;
  const float n = float(kSize3d - 1);
  const float p[3] = {std::clamp(mu, 0.0f, 1.0f) * n, std::clamp(roughness, 0.0f, 1.0f) * n,
                      std::clamp(2 * (ior - 1) / (ior + 1), 0.0f, 1.0f) * n};
  uint32_t i[3];
  float f[3];
  for (int k = 0; k < 3; ++k) {
    i[k] = std::min(uint32_t(p[k]), kSize3d - 2);
    f[k] = p[k] - float(i[k]);
  }
  const auto mix = [](float a, float b, float w) { return a + (b - a) * w; };
  float planes[2];
  for (uint32_t k = 0; k < 2; ++k) {
    const uint32_t r0 = table + ((i[2] + k) * kSize3d + i[1]) * kSize3d + i[0], r1 = r0 + kSize3d;
    planes[k] = mix(mix(t[r0], t[r0 + 1], f[0]), mix(t[r1], t[r1 + 1], f[0]), f[1]);
  }
  return mix(planes[0], planes[1], f[2]);
}

}  // namespace rtwave::albedo
