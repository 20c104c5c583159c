// The built-in path tracer's materials (glTF's BRDF with the KHR_materials_* lobes) against closed
// forms: white furnaces for every lobe (energy is neither lost nor made), the base BRDF's specular at
// roughness 1, Beer-Lambert through a slab with its internal reflections, total internal reflection
// in a prism, unlit and diffuse-transmitting surfaces, and dispersion.
#include <gtest/gtest.h>

#include <cmath>

#include "materials/albedo_tables.h"
#include "render/render_support.h"
#include "rtwave/rtwave.h"
#include "scene/mesh_builder.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

using namespace test;

Environment uniformEnvironment(float radiance) {
  Environment e;
  e.color = {radiance, radiance, radiance};
  return e;
}

// The share of a white furnace (uniform radiance 0.5) the sphere of material `m` sends back: the mean
// over the pixels well inside its outline, divided by the furnace's radiance.
Vec3 furnace(const Material& m, uint32_t spp = 64, uint32_t maxDepth = 0) {
  const Scene scene = sphereScene(m, uniformEnvironment(0.5f));
  const Rendered r = renderPathTraced(scene, 48, 48, spp, maxDepth);
  return sphereMeans(r, scene.camera).inside * 2.0f;
}

Material dielectric(float roughness) {
  Material m;
  m.roughness = roughness;
  m.specular = 1.0f;  // glTF's dielectric: F0 0.04 from ior 1.5
  return m;
}

TEST(Materials, RoughMetalsKeepTheirEnergyInTheFurnace) {
  for (float roughness : {0.25f, 0.5f, 1.0f}) {
    Material m = dielectric(roughness);
    m.metallic = 1.0f;
    EXPECT_NEAR(furnace(m).y, 1.0f, 0.01f) << "roughness " << roughness;
  }
}

TEST(Materials, WhiteDielectricsKeepTheirEnergyAtEveryRoughness) {
  for (float roughness : {0.0f, 0.5f, 1.0f}) EXPECT_NEAR(furnace(dielectric(roughness)).y, 1.0f, 0.01f) << "roughness " << roughness;
}

TEST(Materials, ClearcoatAndSheenOverAWhiteBaseNeitherAddNorLose) {
  Material coated = dielectric(0.6f);
  coated.clearcoat = 1.0f;
  coated.clearcoatRoughness = 0.2f;
  EXPECT_NEAR(furnace(coated).y, 1.0f, 0.01f) << "clearcoat";
  Material cloth = dielectric(0.8f);
  cloth.sheenColor = {1, 1, 1};
  cloth.sheenRoughness = 0.5f;
  EXPECT_NEAR(furnace(cloth).y, 1.0f, 0.01f) << "sheen";
  Material both = cloth;
  both.clearcoat = 1.0f;
  both.clearcoatRoughness = 0.4f;
  EXPECT_NEAR(furnace(both).y, 1.0f, 0.01f) << "sheen under clearcoat";
}

// A sphere of clear glass refracts the uniform environment into itself and out again: it vanishes.
TEST(Materials, ClearGlassIsInvisibleInTheFurnace) {
  for (float roughness : {0.0f, 0.5f}) {
    Material glass = dielectric(roughness);
    glass.transmission = 1.0f;
    glass.thickness = 1.0f;
    EXPECT_NEAR(furnace(glass).y, 1.0f, 0.01f) << "roughness " << roughness;  // at the program's own depth
  }
  Material thin = dielectric(0.3f);
  thin.transmission = 1.0f;  // thin-walled: a soap bubble
  EXPECT_NEAR(furnace(thin).y, 1.0f, 0.01f) << "thin-walled";
}

// glTF's Appendix B: a dielectric keeps its Fresnel layer at roughness 1. Black, only that layer is
// seen: each pixel the layer's albedo at its n.v, [0.04 E + 0.96 E5] (1 + 0.04 (1 - E) / E), by
// quadrature here (albedo_tables.h), against the shader's tables.
TEST(Materials, BaseBrdfKeepsItsSpecularAtRoughnessOne) {
  Material black = dielectric(1.0f);
  black.baseColorFactor = {0, 0, 0, 1};
  const Scene scene = sphereScene(black, uniformEnvironment(1.0f));
  const uint32_t size = 48;
  const Rendered r = renderPathTraced(scene, size, size, 64);
  std::vector<double> table(33);
  for (size_t i = 0; i < table.size(); ++i) {
    const float mu = std::max(float(i) / 32, 0.01f);
    const double e = albedo::ggxAlbedo(mu, 1.0f, 96), e5 = albedo::ggxSchlickAlbedo(mu, 1.0f, 96);
    table[i] = (0.04 * e + 0.96 * e5) * (1 + 0.04 * (1 - e) / e);
  }
  double want = 0, got = 0;
  size_t n = 0;
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const PixelOnSphere p = pixelOnUnitSphere(scene.camera, x, y, size, size);
      if (p.miss >= 0.9f) continue;
      const double mu = std::clamp(double(dot(p.normal, p.toEye)), 0.0, 1.0) * 32;
      const size_t i = std::min<size_t>(size_t(mu), 31);
      want += table[i] + (table[i + 1] - table[i]) * (mu - double(i));
      got += r.at(x, y).y;
      ++n;
    }
  want /= double(n);
  got /= double(n);
  EXPECT_GT(want, 0.01);  // the old "metallic 0 + roughness 1 is Lambertian" rule rendered 0
  EXPECT_NEAR(got, want, 0.03 * want);
}

TEST(Materials, UnlitSurfacesShowTheirBaseColour) {
  Material m;
  m.unlit = true;
  m.baseColorFactor = {0.2f, 0.4f, 0.6f, 1};
  expectNear(furnace(m, 4), Vec3{0.4f, 0.8f, 1.2f}, 1e-5f, "unlit");
}

TEST(Materials, DiffuseTransmissionKeepsTheEnergyItPassesOn) {
  Material leaf;  // a thin Lambertian that lets 60% of its diffuse light through to the other side
  leaf.diffuseTransmission = 0.6f;
  EXPECT_NEAR(furnace(leaf, 64, 24).y, 1.0f, 0.015f);
}

// KHR_materials_anisotropy: the stretched lobe keeps (nearly: its compensation is looked up at the
// lobes' mean roughness) the furnace's energy, and its direction matters: turned by 90 degrees on a
// sphere lit from one side the highlight changes.
TEST(Materials, AnisotropicMetalKeepsItsEnergyAndFollowsItsDirection) {
  Material brushed = dielectric(0.3f);
  brushed.metallic = 1.0f;
  brushed.anisotropyStrength = 0.8f;
  auto withTangents = [](Scene scene) {
    Mesh& mesh = scene.meshes[0];
    mesh.tangents.clear();
    for (const Vec3& p : mesh.positions) {  // along the parallels
      const Vec3 t = normalize(Vec3{-p.z, 0, p.x} + Vec3{1e-6f, 0, 0});
      mesh.tangents.push_back({t.x, t.y, t.z, 1});
    }
    return scene;
  };
  const Scene furnaceScene = withTangents(sphereScene(brushed, uniformEnvironment(0.5f)));
  EXPECT_NEAR(sphereMeans(renderPathTraced(furnaceScene, 48, 48, 64), furnaceScene.camera).inside.y * 2.0f, 1.0f, 0.03f);
  Environment dark = uniformEnvironment(0.0f);
  auto lit = [&](float rotation) {
    Material m = brushed;
    m.anisotropyRotation = rotation;
    Scene scene = withTangents(sphereScene(m, dark));
    PunctualLight light;
    light.type = PunctualLight::Type::Point;
    light.position = {2, 2, 3};
    light.intensity = {20, 20, 20};
    scene.lights = {light};
    return renderPathTraced(scene, 32, 32, 16);
  };
  const Rendered along = lit(0.0f), across = lit(kPi / 2);
  double difference = 0, total = 0;
  for (size_t i = 0; i < along.rgba.size(); i += 4) {
    difference += std::abs(along.rgba[i + 1] - across.rgba[i + 1]);
    total += along.rgba[i + 1];
  }
  EXPECT_GT(difference, 0.2 * total) << "the highlight did not follow the anisotropy direction";
}

// KHR_materials_iridescence: a thin film colours the reflection by interference. A black dielectric
// shows only its reflection: without the film it is grey (Schlick's F is the same in every channel);
// under a 400 nm film the channels part, and the film's hue moves with its thickness.
TEST(Materials, IridescentFilmsColourTheReflection) {
  auto reflection = [](float iridescence, float thickness) {
    Material m = dielectric(0.2f);
    m.baseColorFactor = {0, 0, 0, 1};
    m.iridescence = iridescence;
    m.iridescenceThicknessMax = thickness;
    const Scene scene = sphereScene(m, uniformEnvironment(1.0f));
    return sphereMeans(renderPathTraced(scene, 32, 32, 32), scene.camera).inside;
  };
  auto spread = [](Vec3 c) { return (std::max({c.x, c.y, c.z}) - std::min({c.x, c.y, c.z})) / std::max({c.x, c.y, c.z}); };
  const Vec3 plain = reflection(0.0f, 400.0f), thin = reflection(1.0f, 400.0f), thicker = reflection(1.0f, 600.0f);
  EXPECT_LT(spread(plain), 0.01f) << plain.x << " " << plain.y << " " << plain.z;
  EXPECT_GT(spread(thin), 0.15f) << thin.x << " " << thin.y << " " << thin.z;
  EXPECT_GT(std::abs(thin.x / thin.z - thicker.x / thicker.z), 0.1f) << "the hue does not move with the film's thickness";
  const Vec3 vanishing = reflection(1.0f, 0.0f);
  expectNear(vanishing, plain, 0.03f, "a film of thickness 0 is no film");
}

// Khronos' ClearCoatTest (as Debian ships it): its coated sample must not look like its base sample
// (the issue this was built for). Each seen close up from the front, lit by a wide sun (10 degrees)
// behind the camera: the smooth coat (roughness 0.03) mirrors it as a bright disc, which the rough
// base (roughness 0.44) spreads into a dim highlight.
TEST(Materials, KhronosClearCoatTestShowsItsCoat) {
  Scene scene = loadGltf(test::kClearCoatTest);
  scene.environment.color = {0.05f, 0.05f, 0.05f};
  const Vec3 back{0, 0, 1};  // the samples face +z
  scene.sun = {true, back, {3, 3, 3}, 10.0f};
  scene.lights.clear();
  auto brightest = [&](uint32_t node) {  // the instance of glTF node `node` (its custom index)
    const auto it = std::find_if(scene.instances.begin(), scene.instances.end(),
                                 [&](const Instance& i) { return i.customIndex == node; });
    EXPECT_NE(it, scene.instances.end()) << "node " << node;
    const Aabb box = scene.meshes[it->mesh].triangleCount() ? [&] {
      Aabb b;
      for (const Vec3& p : scene.meshes[it->mesh].positions) b.grow(it->objectToWorld.transformPoint(p));
      return b;
    }() : Aabb{};
    Scene view = scene;
    const Vec3 centre = (box.lo + box.hi) * 0.5f;
    view.camera = {centre + back * (2.5f * length(box.hi - box.lo)), centre, {0, 1, 0}, 20.0f};
    const Rendered r = renderPathTraced(view, 48, 48, 16);
    float most = 0;
    for (size_t i = 0; i < r.rgba.size(); i += 4) most = std::max(most, r.rgba[i + 1]);
    return most;
  };
  const float base = brightest(0), coated = brightest(1);  // BaseLayerSample, ClearCoatSample
  EXPECT_GT(coated, 3.0f * base) << "brightest pixel of the coated sample " << coated << ", of the base sample " << base;
}

// A closed box mesh from `lo` to `hi` with outward faces.
Mesh boxMesh(const std::string& name, Vec3 lo, Vec3 hi) {
  MeshBuilder b(name);
  b.box(Aabb{lo, hi}, 0);
  return b.take();
}

// An emissive square of radiance `radiance` and half-side `half` at z = `z`, facing +z, in an
// otherwise black scene.
Scene emitterBehind(float z, float radiance, float half = 20.0f) {
  Scene scene;
  scene.name = "emitter";
  MeshBuilder light("light");
  light.quad({-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}, 0);
  scene.meshes.push_back(light.take());
  Material emitter;
  emitter.baseColorFactor = {0, 0, 0, 1};
  emitter.emissive = {radiance, radiance, radiance};
  scene.materials.push_back(emitter);
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.environment.color = {0, 0, 0};
  scene.sun.enabled = false;
  return scene;
}

// Seen at normal incidence through a smooth absorbing slab (index n, internal transmittance tau), a
// light keeps (1 - R)^2 tau / (1 - R^2 tau^2) of its radiance, R = ((n - 1) / (n + 1))^2: both faces'
// Fresnel, the Beer-Lambert absorption and every pair of internal reflections summed. At n = 3 the
// internal reflections add 1.6%, four times the tolerance.
TEST(Materials, SlabAttenuatesByBeerLambertWithItsInternalReflections) {
  const float ior = 3.0f, thickness = 0.5f, tau = 0.5f;
  Scene scene = emitterBehind(-5.0f, 2.0f);
  scene.meshes.push_back(boxMesh("slab", {-10, -10, -thickness}, {10, 10, 0}));
  Material glass = dielectric(0.0f);
  glass.ior = ior;
  glass.transmission = 1.0f;
  glass.thickness = thickness;
  glass.attenuationColor = {tau, tau, tau};  // over one slab thickness
  glass.attenuationDistance = thickness;
  scene.materials.push_back(glass);
  scene.instances.push_back({1, Mat3x4::identity(), 0, 0xFF});
  for (Mesh& mesh : scene.meshes) mesh.triangleMaterial.assign(mesh.triangleCount(), uint32_t(&mesh - scene.meshes.data()));
  scene.camera = {{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 2.0f};
  const float r = (ior - 1) * (ior - 1) / ((ior + 1) * (ior + 1));
  const float want = 2.0f * (1 - r) * (1 - r) * tau / (1 - r * r * tau * tau);
  EXPECT_NEAR(renderPathTraced(scene, 16, 16, 256, 16).mean().y, want, 0.004f * want);
}

// A right-angle prism: light entering a leg face at normal incidence meets the hypotenuse at 45
// degrees and, past the critical angle (41.8 degrees at index 1.5), is reflected entirely, out through
// the other leg: the light below is seen at (1 - R)^2 of its radiance. At index 1.3 (critical angle
// 50.3 degrees) most of it leaves through the hypotenuse instead.
// A slab of thickness d turned by theta displaces a ray sideways by d sin(theta - theta_t) / cos
// theta_t (Snell: sin theta = n sin theta_t) without turning it: through a 45-degree slab of index 1.5
// and 0.2 m, the edge of a light 10 m away appears 6.6 cm off, 12 pixels of this narrow view.
TEST(Materials, RefractionShiftsTheImageThroughASlab) {
  const float thickness = 0.2f, theta = kPi / 4, ior = 1.5f;
  auto edge = [&](bool slab) {
    Scene scene = emitterBehind(-5.0f, 1.0f);
    // Keep the light's half x > 0: an edge through the view's centre.
    Mesh& light = scene.meshes[0];
    for (Vec3& p : light.positions) p.x = std::max(p.x, 0.0f);
    if (slab) {
      scene.meshes.push_back(boxMesh("slab", {-1, -1, -thickness / 2}, {1, 1, thickness / 2}));
      Material glass = dielectric(0.0f);
      glass.ior = ior;
      glass.transmission = 1.0f;
      glass.thickness = thickness;
      scene.materials.push_back(glass);
      scene.meshes[1].triangleMaterial.assign(scene.meshes[1].triangleCount(), 1);
      scene.instances.push_back({1, Mat3x4::rotation({0, 1, 0}, theta), 0, 0xFF});
    }
    scene.camera = {{0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 2.0f};
    const uint32_t size = 64;
    const Rendered r = renderPathTraced(scene, size, size, 16, 16);
    // The lit share of each row (antialiased: sub-pixel), scaled by the lit plateau's radiance.
    double plateau = 0, lit = 0;
    for (uint32_t y = 0; y < size; ++y) plateau += r.at(size - 1, y).y + r.at(size - 2, y).y;
    plateau /= 2.0 * size;
    for (uint32_t y = 0; y < size; ++y)
      for (uint32_t x = 0; x < size; ++x) lit += r.at(x, y).y / plateau;
    return lit / size;  // lit pixels per row
  };
  const double pixel = 10.0 * 2.0 * std::tan(1.0 * kPi / 180) / 64;  // ray spacing at the light
  const double thetaT = std::asin(std::sin(theta) / ior);
  const double want = thickness * std::sin(theta - thetaT) / std::cos(thetaT);
  const double got = (edge(false) - edge(true)) * pixel;
  EXPECT_NEAR(got, want, 0.08 * want) << "shift " << got << " m, Snell's " << want << " m";
}

// The light below a right-angle prism, seen through it: entering a leg face at normal incidence, the
// camera's rays meet the hypotenuse at 45 degrees (materials of index `ior`, dispersion as given).
Vec3 seenThroughPrism(float ior, float dispersion) {
  // The light: 4 m wide at y = -3 facing +y, under where the totally reflected rays leave (x = 1.2);
  // those refracted out of the hypotenuse meet its plane past x = 5.
  Scene scene = emitterBehind(0.0f, 1.0f, 2.0f);
  scene.instances[0].objectToWorld = Mat3x4::translation({1.2f, -3, 0}) * Mat3x4::rotation({1, 0, 0}, -kPi / 2);
  MeshBuilder prism("prism");
  const Vec3 a0{0, 0, -2}, b0{2, 0, -2}, c0{0, 2, -2}, a1{0, 0, 2}, b1{2, 0, 2}, c1{0, 2, 2};
  auto triangle = [&](Vec3 p, Vec3 q, Vec3 r) { prism.triangle(prism.vertex(p, {}), prism.vertex(q, {}), prism.vertex(r, {}), 0); };
  triangle(a0, c0, b0);  // the ends
  triangle(a1, b1, c1);
  prism.quad(a0, b0, b1, a1, 0);  // leg y = 0 (faces -y)
  prism.quad(a0, a1, c1, c0, 0);  // leg x = 0 (faces -x)
  prism.quad(b0, c0, c1, b1, 0);  // hypotenuse
  scene.meshes.push_back(prism.take());
  Material glass = dielectric(0.0f);
  glass.ior = ior;
  glass.dispersion = dispersion;
  glass.transmission = 1.0f;
  glass.thickness = 1.0f;
  scene.materials.push_back(glass);
  scene.meshes[1].triangleMaterial.assign(scene.meshes[1].triangleCount(), 1);
  scene.instances.push_back({1, Mat3x4::identity(), 0, 0xFF});
  scene.camera = {{-6, 0.8f, 0}, {0, 0.8f, 0}, {0, 1, 0}, 3.0f};
  return renderPathTraced(scene, 16, 16, 64, 16).mean();
}

// Past the critical angle (41.8 degrees at index 1.5) the hypotenuse reflects everything, out through
// the other leg: the light is seen at (1 - R)^2 of its radiance. At index 1.3 (critical angle 50.3
// degrees) most of it leaves through the hypotenuse instead.
TEST(Materials, PrismReflectsTotallyPastTheCriticalAngle) {
  EXPECT_NEAR(seenThroughPrism(1.5f, 0.0f).y, 0.96f * 0.96f, 0.01f);
  EXPECT_LT(seenThroughPrism(1.3f, 0.0f).y, 0.5f);
}

// KHR_materials_dispersion splits white light: at index 1.42 (critical angle 44.8 degrees) the
// hypotenuse reflects every wavelength, but with dispersion 2 (Abbe number 10) those past 616 nm
// fall below index 1.4142, where 45 degrees no longer reflects totally: the light seen loses its red
// and keeps its blue. Without dispersion it stays white. The spectral weights average to white, so a
// dispersive glass sphere still vanishes in the furnace.
TEST(Materials, DispersionSplitsWhiteLightIntoItsSpectrum) {
  const Vec3 white = seenThroughPrism(1.42f, 0.0f), split = seenThroughPrism(1.42f, 2.0f);
  EXPECT_NEAR(white.x / white.z, 1.0f, 0.02f) << white.x << " " << white.y << " " << white.z;
  EXPECT_LT(split.x / split.z, 0.85f) << split.x << " " << split.y << " " << split.z;
  EXPECT_GT(split.z, 0.8f * white.z) << "blue is reflected totally at every dispersion";
  Material glass = dielectric(0.0f);
  glass.transmission = 1.0f;
  glass.thickness = 1.0f;
  glass.dispersion = 1.0f;
  const Vec3 seen = furnace(glass, 64, 24);
  expectNear(seen, Vec3{1, 1, 1}, 0.02f, "dispersive glass in the furnace");
}

}  // namespace
}  // namespace rtwave
