#include "materials/microfacet.h"

#include <algorithm>
#include <cmath>

namespace rtwave::microfacet {

float ggxAlpha(float roughness) {
  return std::max(roughness * roughness, kMinAlpha);
}

float ggxD(float alpha, float cosH) {
  const float a2 = alpha * alpha, d = cosH * cosH * (a2 - 1) + 1;
  return a2 / (kPi * d * d);
}

float smithLambda(float alpha, float cosTheta) {
  const float c2 = std::max(cosTheta * cosTheta, 1e-8f);
  return 0.5f * (std::sqrt(1 + alpha * alpha * (1 - c2) / c2) - 1);
}

Vec3 sampleVisibleNormal(float alpha, Vec3 v, float u1, float u2) {
  const Vec3 vh = normalize(Vec3{alpha * v.x, alpha * v.y, v.z});
  const float len2 = vh.x * vh.x + vh.y * vh.y;
  const Vec3 t1 = len2 > 0 ? Vec3{-vh.y, vh.x, 0} * (1 / std::sqrt(len2)) : Vec3{1, 0, 0};
  const Vec3 t2 = cross(vh, t1);
  const float r = std::sqrt(u1), phi = 2 * kPi * u2;
  const float p1 = r * std::cos(phi), s = 0.5f * (1 + vh.z);
  const float p2 = (1 - s) * std::sqrt(std::max(0.0f, 1 - p1 * p1)) + s * r * std::sin(phi);
  const Vec3 nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1 - p1 * p1 - p2 * p2));
  return normalize(Vec3{alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)});
}

float dielectricFresnel(float cosI, float eta) {
  const float c = std::clamp(cosI, 0.0f, 1.0f);
  const float sin2T = (1 - c * c) / (eta * eta);
  if (sin2T >= 1) return 1;
  const float cosT = std::sqrt(1 - sin2T);
  const float rs = (c - eta * cosT) / (c + eta * cosT), rp = (eta * c - cosT) / (eta * c + cosT);
  return 0.5f * (rs * rs + rp * rp);
}

float sheenD(float alpha, float cosH) {
  const float inv = 1 / alpha, sin2 = std::max(0.0f, 1 - cosH * cosH);
  return (2 + inv) * std::pow(sin2, 0.5f * inv) / (2 * kPi);
}

namespace {
float sheenL(float x, float alpha) {
  const float t = (1 - alpha) * (1 - alpha);
  const auto mix = [t](float a, float b) { return a + (b - a) * t; };
  const float a = mix(21.5473f, 25.3245f), b = mix(3.82987f, 3.32435f), c = mix(0.19823f, 0.16801f),
              d = mix(-1.97760f, -1.27393f), e = mix(-4.32054f, -4.85967f);
  return a / (1 + b * std::pow(x, c)) + d * x + e;
}
float sheenLambda(float alpha, float cosTheta) {
  return cosTheta < 0.5f ? std::exp(sheenL(cosTheta, alpha)) : std::exp(2 * sheenL(0.5f, alpha) - sheenL(1 - cosTheta, alpha));
}
}  // namespace

float sheenVisibility(float alpha, float nv, float nl) {
  return 1 / ((1 + sheenLambda(alpha, nv) + sheenLambda(alpha, nl)) * (4 * nv * nl));
}

}  // namespace rtwave::microfacet
