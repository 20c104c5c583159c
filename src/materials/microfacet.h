// The microfacet functions the path tracer's BSDF is made of, on the CPU: the same expressions as
// src/trace/rt_materials.wgsl (rtGgx*, rtSheen*, rtDielectricFresnel), for the albedo tables the
// shaders' energy compensation reads (albedo_tables.h) and for the tests.
#pragma once

#include "rtwave/math.h"

namespace rtwave::microfacet {

inline constexpr float kPi = 3.14159265358979f;
// GGX alpha floor: roughness 0 stays a (very) sharp lobe, not a delta (RT_MIN_GGX_ALPHA).
inline constexpr float kMinAlpha = 0.002f;
// Sheen roughness floor, so that the Charlie exponent 1 / alpha stays finite (RT_MIN_SHEEN_ALPHA).
inline constexpr float kMinSheenAlpha = 0.0025f;

[[nodiscard]] float ggxAlpha(float roughness);  // max(roughness^2, kMinAlpha)
[[nodiscard]] float ggxD(float alpha, float cosH);
[[nodiscard]] float smithLambda(float alpha, float cosTheta);
// A microfacet normal from the GGX distribution of normals visible from v (Heitz 2018), local frame
// with the normal +z; u in [0, 1)^2.
[[nodiscard]] Vec3 sampleVisibleNormal(float alpha, Vec3 v, float u1, float u2);
// Unpolarized Fresnel reflectance of a smooth interface, cosI the cosine on the incident side,
// eta = n_transmitted / n_incident; 1 past the critical angle.
[[nodiscard]] float dielectricFresnel(float cosI, float eta);
// Estevez and Kulla's Charlie sheen: the distribution and its visibility term (glTF KHR_materials_sheen).
[[nodiscard]] float sheenD(float alpha, float cosH);
[[nodiscard]] float sheenVisibility(float alpha, float nv, float nl);

}  // namespace rtwave::microfacet
