// Directional albedos of the microfacet lobes, tabulated for the energy compensation of the path
// tracer's BSDF: rtGgxAlbedo, rtGgxSchlickAlbedo, rtSheenAlbedo and rtGlassAlbedo in
// src/trace/rt_materials.wgsl read them, bilinearly (trilinearly for glass), from the scene data.
// Each entry is the expectation of exactly what the shaders' sampling weighs a direction by
// (microfacet.h), so a lobe divided by its entry keeps the energy that arrives.
#pragma once

#include <cstdint>
#include <span>

namespace rtwave::albedo {

// 2D tables: kSize2d x kSize2d, rows by roughness, columns by mu = n.v, node i at i / (kSize2d - 1)
// (mu clamped to kMinMu). The glass tables: kSize3d^3, planes by ior node, rows by roughness,
// columns by mu; ior node k at t = k / (kSize3d - 1) with t = 2 (ior - 1) / (ior + 1), ior 1 to 3.
inline constexpr uint32_t kSize2d = 32;
inline constexpr uint32_t kSize3d = 16;
inline constexpr float kMinMu = 1e-3f;
inline constexpr uint32_t kGgx = 0;                                   // GGX reflection, Fresnel 1
inline constexpr uint32_t kGgxSchlick = kGgx + kSize2d * kSize2d;     // the same weighted by (1 - v.h)^5
inline constexpr uint32_t kSheen = kGgxSchlick + kSize2d * kSize2d;   // Charlie sheen
inline constexpr uint32_t kGlassEnter = kSheen + kSize2d * kSize2d;   // rough dielectric, eta = ior
inline constexpr uint32_t kGlassExit = kGlassEnter + kSize3d * kSize3d * kSize3d;  // eta = 1 / ior
inline constexpr uint32_t kTableFloats = kGlassExit + kSize3d * kSize3d * kSize3d;

// The albedos by quadrature on an n x n grid of the sampling's two dimensions.
[[nodiscard]] double ggxAlbedo(float mu, float roughness, int n);
[[nodiscard]] double ggxSchlickAlbedo(float mu, float roughness, int n);
[[nodiscard]] double sheenAlbedo(float mu, float roughness, int n);
// Reflection and refraction of a rough interface (eta = n_transmitted / n_incident), exact Fresnel.
[[nodiscard]] double glassAlbedo(float mu, float roughness, float eta, int n);

[[nodiscard]] float nodeMu(uint32_t i, uint32_t size);
[[nodiscard]] float nodeIor(uint32_t k);

// Every table, computed (tools/make_albedo_tables writes them to albedo_tables_data.cpp).
void computeTables(float* out, int n2d, int n3d);
// The tables as checked in.
[[nodiscard]] std::span<const float> tables();
// Their lookups as the shaders make them (rtAlbedo2d, rtGlassAlbedo): bilinear in (mu, roughness) in
// the 2D table starting at `table`; trilinear for glass, in eta's table (enter or exit).
[[nodiscard]] float lookup2d(uint32_t table, float mu, float roughness);
[[nodiscard]] float lookupGlass(float mu, float roughness, float eta);

}  // namespace rtwave::albedo
