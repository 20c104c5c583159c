// The checked-in microfacet albedo tables (src/materials/albedo_tables_data.cpp) are what
// albedo_tables.cpp computes: a sample of entries of every table, recomputed at the generator's
// quadrature (tools/make_albedo_tables regenerates the file when microfacet.cpp changes).
#include <gtest/gtest.h>

#include <cmath>

#include "materials/albedo_tables.h"

namespace rtwave {
namespace {

using namespace albedo;

TEST(AlbedoTables, CheckedInEntriesAreTheComputedOnes) {
  const std::span<const float> t = tables();
  ASSERT_EQ(t.size(), kTableFloats);
  for (uint32_t r : {0u, 7u, 19u, 31u})
    for (uint32_t i : {0u, 3u, 16u, 31u}) {
      const float mu = nodeMu(i, kSize2d), roughness = float(r) / float(kSize2d - 1);
      const uint32_t at = r * kSize2d + i;
      EXPECT_NEAR(t[kGgx + at], ggxAlbedo(mu, roughness, 256), 1e-6) << "GGX r " << r << " mu " << i;
      EXPECT_NEAR(t[kGgxSchlick + at], ggxSchlickAlbedo(mu, roughness, 256), 1e-6) << "GGX Schlick r " << r << " mu " << i;
      EXPECT_NEAR(t[kSheen + at], sheenAlbedo(mu, roughness, 256), 1e-6) << "sheen r " << r << " mu " << i;
    }
  for (uint32_t k : {1u, 6u, 15u})
    for (uint32_t r : {0u, 8u, 15u})
      for (uint32_t i : {0u, 5u, 15u}) {
        const float mu = nodeMu(i, kSize3d), roughness = float(r) / float(kSize3d - 1), ior = nodeIor(k);
        const uint32_t at = (k * kSize3d + r) * kSize3d + i;
        EXPECT_NEAR(t[kGlassEnter + at], glassAlbedo(mu, roughness, ior, 128), 1e-6) << "glass in " << k << " " << r << " " << i;
        EXPECT_NEAR(t[kGlassExit + at], glassAlbedo(mu, roughness, 1 / ior, 128), 1e-6) << "glass out " << k << " " << r << " " << i;
      }
}

// The quadrature converges: the generator's entries agree with a finer grid to the 1e-3 the furnace
// tests' 1% rests on.
TEST(AlbedoTables, QuadratureHasConverged) {
  for (float roughness : {0.1f, 0.5f, 1.0f})
    for (float mu : {0.05f, 0.5f, 1.0f}) {
      EXPECT_NEAR(ggxAlbedo(mu, roughness, 256), ggxAlbedo(mu, roughness, 512), 1e-3);
      EXPECT_NEAR(sheenAlbedo(mu, roughness, 256), sheenAlbedo(mu, roughness, 512), 1e-3);
      EXPECT_NEAR(glassAlbedo(mu, roughness, 1.5f, 128), glassAlbedo(mu, roughness, 1.5f, 384), 1e-3);
      EXPECT_NEAR(glassAlbedo(mu, roughness, 1 / 1.5f, 128), glassAlbedo(mu, roughness, 1 / 1.5f, 384), 1e-3);
    }
}

// Between the nodes the lookups stay close to the albedos themselves (what the furnace tests' 1%
// rests on), away from grazing incidence, where the albedos change fastest.
TEST(AlbedoTables, InterpolationStaysCloseToTheQuadrature) {
  double worstGgx = 0, worstSheen = 0, worstGlass = 0;
  for (float mu = 0.2f; mu <= 1.0f; mu += 0.0937f)
    for (float roughness = 0.0f; roughness <= 1.0f; roughness += 0.0713f) {
      worstGgx = std::max(worstGgx, std::abs(lookup2d(kGgx, mu, roughness) - ggxAlbedo(mu, roughness, 128)));
      worstSheen = std::max(worstSheen, std::abs(lookup2d(kSheen, mu, roughness) - sheenAlbedo(mu, roughness, 128)));
      for (float eta : {1.33f, 1.5f, 1 / 1.5f})
        worstGlass = std::max(worstGlass, std::abs(lookupGlass(mu, roughness, eta) - glassAlbedo(mu, roughness, eta, 96)));
    }
  EXPECT_LT(worstGgx, 0.005);
  EXPECT_LT(worstSheen, 0.01);
  EXPECT_LT(worstGlass, 0.02);
  std::printf("worst interpolation error for mu >= 0.2: GGX %.4f, sheen %.4f, glass %.4f\n", worstGgx, worstSheen, worstGlass);
}

// White GGX reflection against an independent quadrature over the hemisphere of l (not of the
// visible normals the tables integrate over).
TEST(AlbedoTables, GgxAlbedoMatchesAHemisphereQuadrature) {
  const double pi = 3.14159265358979;
  for (float roughness : {0.3f, 0.7f, 1.0f})
    for (double mu : {0.2, 0.6, 1.0}) {
      const double alpha = double(roughness) * roughness, a2 = alpha * alpha, sinV = std::sqrt(1 - mu * mu);
      auto lambda = [&](double c) { return 0.5 * (std::sqrt(1 + a2 * (1 - c * c) / (c * c)) - 1); };
      const int nz = 1024, nphi = 512;
      double sum = 0;
      for (int i = 0; i < nz; ++i) {
        const double z = (i + 0.5) / nz, r = std::sqrt(1 - z * z);
        for (int j = 0; j < nphi; ++j) {
          const double phi = 2 * pi * (j + 0.5) / nphi;
          const double hx = sinV + r * std::cos(phi), hy = r * std::sin(phi), hz = mu + z;
          const double ch = hz / std::sqrt(hx * hx + hy * hy + hz * hz);
          const double d = ch * ch * (a2 - 1) + 1;
          sum += a2 / (pi * d * d) / (1 + lambda(mu) + lambda(z)) / (4 * mu);
        }
      }
      EXPECT_NEAR(ggxAlbedo(float(mu), roughness, 256), sum / nz * (2 * pi / nphi), 2e-3) << roughness << " " << mu;
    }
}

}  // namespace
}  // namespace rtwave
