// The built-in scenes: "triangle", "cubes:N", "atrium", "materials" and "lamps:N". Deterministic: no clock, no global RNG.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "scene/mesh_builder.h"
#include "scene/mesh_utils.h"

namespace rtwave {

namespace {

constexpr float kPi = 3.14159265358979f;

// ---- procedural textures ----

uint32_t hash2(int x, int y, uint32_t seed) {
  uint32_t h = uint32_t(x) * 0x8DA6B343u ^ uint32_t(y) * 0xD8163841u ^ seed * 0xCB1AB31Fu;
  h ^= h >> 13;
  h *= 0x5BD1E995u;
  return h ^ (h >> 15);
}

// Value noise in [0, 1) with wrap-around at `period` cells, so textures tile.
float valueNoise(float x, float y, int period, uint32_t seed) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float fx = x - float(x0), fy = y - float(y0);
  auto at = [&](int i, int j) {
    return float(hash2(((i % period) + period) % period, ((j % period) + period) % period, seed) & 0xFFFF) / 65536.0f;
  };
  const float sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const float a = at(x0, y0) + (at(x0 + 1, y0) - at(x0, y0)) * sx;
  const float b = at(x0, y0 + 1) + (at(x0 + 1, y0 + 1) - at(x0, y0 + 1)) * sx;
  return a + (b - a) * sy;
}

float fbm(float u, float v, int baseCells, uint32_t seed) {
  float sum = 0, amp = 0.5f, norm = 0;
  for (int octave = 0, cells = baseCells; octave < 4; ++octave, cells *= 2, amp *= 0.5f) {
    sum += amp * valueNoise(u * float(cells), v * float(cells), cells, seed + uint32_t(octave));
    norm += amp;
  }
  return sum / norm;
}

template <typename F>
Texture makeTexture(const std::string& name, uint32_t size, F colorAt) {
  Texture tex;
  tex.name = name;
  Texture::Level level;
  level.width = level.height = size;
  level.rgba.resize(size_t(size) * size * 4);
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const Vec3 c = colorAt((float(x) + 0.5f) / float(size), (float(y) + 0.5f) / float(size));
      uint8_t* p = &level.rgba[(size_t(y) * size + x) * 4];
      p[0] = uint8_t(std::clamp(c.x, 0.0f, 1.0f) * 255.0f + 0.5f);
      p[1] = uint8_t(std::clamp(c.y, 0.0f, 1.0f) * 255.0f + 0.5f);
      p[2] = uint8_t(std::clamp(c.z, 0.0f, 1.0f) * 255.0f + 0.5f);
      p[3] = 255;
    }
  tex.mips.push_back(std::move(level));
  tex.generateMips();
  return tex;
}

Vec3 mix(Vec3 a, Vec3 b, float t) { return a + (b - a) * t; }

// ---- triangle ----

Scene triangleScene() {
  Scene scene;
  scene.name = "triangle";
  MeshBuilder b("triangle");
  const uint32_t v0 = b.vertex({-1, -1, 0}, {0, 0}), v1 = b.vertex({1, -1, 0}, {1, 0}), v2 = b.vertex({0, 1, 0}, {0.5f, 1});
  b.triangle(v0, v1, v2, 0);
  scene.meshes.push_back(b.take());
  Material m;
  m.name = "orange";
  m.baseColorFactor = {0.9f, 0.55f, 0.2f, 1};
  scene.materials.push_back(m);
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.camera = {{0, 0, 2.5f}, {0, 0, 0}, {0, 1, 0}, 60.0f};
  return scene;
}

// ---- cubes:N ----

Scene cubesScene(int n) {
  Scene scene;
  scene.name = "cubes:" + std::to_string(n);
  MeshBuilder b("cube");
  b.box({{-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}}, 0);
  scene.meshes.push_back(b.take());
  Material m;
  m.name = "cube";
  m.baseColorFactor = {0.75f, 0.75f, 0.78f, 1};
  scene.materials.push_back(m);
  const float spacing = 2.0f, offset = 0.5f * float(n - 1) * spacing;
  uint32_t index = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x, ++index) {
        const Vec3 p{float(x) * spacing - offset, float(y) * spacing - offset, float(z) * spacing - offset};
        // A deterministic per-instance turn, so instance bounds are not all alike.
        const float angle = float(hash2(x, y * 131 + z, 7) % 628) / 100.0f;
        const Mat3x4 xf = Mat3x4::translation(p) * Mat3x4::rotation(normalize(Vec3{0.3f, 1.0f, 0.2f}), angle);
        scene.instances.push_back({0, xf, index, 0xFF});
      }
  scene.sun.direction = normalize(Vec3{0.4f, 1.0f, 0.3f});
  scene.camera = defaultCameraFor(scene);
  return scene;
}

// ---- atrium ----
// A Sponza-sized interior: a court 28 m x 10 m open to the sky, surrounded on two floors by colonnades
// of round columns carrying semicircular arches, a balustrade along the gallery, hanging cloth
// banners, potted plants with alpha-masked leaves, a tiled floor on a slab, and the outer walls; closed
// and outward-wound (one-sided surfaces are seen from their front). About 250k triangles, in a few
// hundred instances.

enum AtriumMaterial : uint32_t {
  kTiles, kStone, kPlaster, kBannerRed, kBannerGreen, kBannerBlue, kTerracotta, kLeaves, kMaterialCount
};

struct AtriumLayout {
  static constexpr float courtX = 14.0f, courtZ = 5.0f;  // half-extents of the open court
  static constexpr float aisle = 3.5f;                   // depth of the colonnaded aisles
  static constexpr float groundHeight = 5.0f, galleryY = 6.0f, upperHeight = 4.0f, roofY = 11.5f;
};

Mesh columnMesh(const std::string& name, float radius, float height) {
  MeshBuilder b(name);
  const float plinth = 0.25f, capital = 0.35f;
  b.box({{-radius * 1.4f, 0, -radius * 1.4f}, {radius * 1.4f, plinth, radius * 1.4f}}, kStone);
  // Base moulding, shaft with a slight entasis, capital flaring to the abacus.
  b.lathe({0, plinth, 0}, 32, 6, [&](float v) { return Vec2{radius * (1.25f - 0.25f * v + 0.08f * std::sin(v * kPi)), 0.2f * v}; },
          kStone);
  const float shaftBottom = plinth + 0.2f, shaftTop = height - capital - 0.12f;
  b.lathe({0, shaftBottom, 0}, 32, 16,
          [&](float v) { return Vec2{radius * (1.0f - 0.12f * v * v), (shaftTop - shaftBottom) * v}; }, kStone, {2, 6});
  b.lathe({0, shaftTop, 0}, 32, 6, [&](float v) { return Vec2{radius * (0.88f + 0.55f * v * v), capital * v}; },
          kStone);
  b.box({{-radius * 1.5f, height - 0.12f, -radius * 1.5f}, {radius * 1.5f, height, radius * 1.5f}}, kStone);
  return b.take();
}

// An arch block between two columns `2 * halfWidth` apart: a semicircular opening of width `span`
// springing at y = 0, the wall above it up to y = top, and piers over the columns from y = pierBottom
// (the capitals' top). Depth along z.
Mesh archMesh(const std::string& name, float span, float halfWidth, float pierBottom, float top, float depth) {
  MeshBuilder b(name);
  const float r = 0.5f * span, hz = 0.5f * depth;
  const int n = 48;
  // Intrados: the half-cylinder underside, facing down and inwards (towards the opening's axis).
  b.surface(n, 4, [&](float u, float v) {
    const float a = kPi * (1.0f - u);
    return Vec3{r * std::cos(a), r * std::sin(a), -hz + depth * v};
  }, kStone, {4, 1});
  // Front and back faces: each intrados point joined to the point straight above it on y = top.
  for (int side = 0; side < 2; ++side) {
    const float z = side == 0 ? hz : -hz;
    b.surface(n, 1, [&](float u, float v) {
      const float a = kPi * (side == 0 ? 1.0f - u : u);
      const float x = r * std::cos(a), y = r * std::sin(a);
      return Vec3{x, y + (top - y) * v, z};
    }, kStone, {4, 1});
  }
  b.box({{-halfWidth, top - 0.15f, -hz}, {halfWidth, top, hz}}, kStone, 0.5f);
  b.box({{r, pierBottom, -hz}, {halfWidth, top, hz}}, kStone, 0.5f);
  b.box({{-halfWidth, pierBottom, -hz}, {-r, top, hz}}, kStone, 0.5f);
  // Below the piers the intrados reaches down past the capitals: close the masonry's flanks there.
  b.quad({r, 0, hz}, {r, 0, -hz}, {r, pierBottom, -hz}, {r, pierBottom, hz}, kStone);
  b.quad({-r, 0, -hz}, {-r, 0, hz}, {-r, pierBottom, hz}, {-r, pierBottom, -hz}, kStone);
  return b.take();
}

Mesh balusterMesh() {
  MeshBuilder b("baluster");
  // The turned body, capped at both ends (the first and last ring run to the axis): a closed solid.
  constexpr int kBodyRings = 14;
  b.lathe({0, 0, 0}, 16, kBodyRings + 2, [](float v) {
    const float t = std::clamp((v * float(kBodyRings + 2) - 1.0f) / float(kBodyRings), 0.0f, 1.0f);
    const float r = 0.05f + 0.035f * std::sin(t * kPi * 1.5f + 0.3f) * std::sin(t * kPi);
    const bool cap = v <= 0.0f || v >= 1.0f;
    return Vec2{cap ? 0.0f : r, 0.9f * t};
  }, kStone);
  return b.take();
}

Mesh bannerMesh(uint32_t material, float width, float height, uint32_t seed) {
  MeshBuilder b("banner");
  const float phase = float(seed % 100) / 100.0f * 2.0f * kPi;
  // Hangs from its top edge (v = 0) downwards, in folds that deepen towards the hem.
  b.surface(40, 60, [&](float u, float v) {
    const float fold = 0.08f * v * std::sin(u * 6.0f * kPi + phase) + 0.12f * v * v;
    const float sag = 0.05f * std::sin(u * kPi);
    return Vec3{(u - 0.5f) * width, -v * height - sag * (1.0f - v), fold};
  }, material, {1, 1});
  return b.take();
}

Mesh tileMesh() {
  MeshBuilder b("floor tile");
  b.box({{0.02f, -0.05f, 0.02f}, {0.98f, 0.0f, 0.98f}}, kTiles, 1.0f);
  return b.take();
}

Mesh wallsMesh() {
  using L = AtriumLayout;
  MeshBuilder b("walls");
  const float ox = L::courtX + L::aisle, oz = L::courtZ + L::aisle, t = 0.4f;
  // The slab the floor tiles lie on: the joints between tiles show it, and nothing falls through.
  b.box({{-ox - t, -0.4f, -oz - t}, {ox + t, -0.04f, oz + t}}, kStone, 0.5f);
  b.box({{-ox - t, -0.05f, -oz - t}, {ox + t, L::roofY, -oz}}, kPlaster, 0.5f);
  b.box({{-ox - t, -0.05f, oz}, {ox + t, L::roofY, oz + t}}, kPlaster, 0.5f);
  b.box({{-ox - t, -0.05f, -oz}, {-ox, L::roofY, oz}}, kPlaster, 0.5f);
  b.box({{ox, -0.05f, -oz}, {ox + t, L::roofY, oz}}, kPlaster, 0.5f);
  // Gallery floor and aisle roofs: slabs over the aisles on all four sides.
  for (float y : {L::galleryY - 0.3f, L::roofY - 0.3f}) {
    b.box({{-ox, y, L::courtZ}, {ox, y + 0.3f, oz}}, kStone, 0.5f);
    b.box({{-ox, y, -oz}, {ox, y + 0.3f, -L::courtZ}}, kStone, 0.5f);
    b.box({{L::courtX, y, -L::courtZ}, {ox, y + 0.3f, L::courtZ}}, kStone, 0.5f);
    b.box({{-ox, y, -L::courtZ}, {-L::courtX, y + 0.3f, L::courtZ}}, kStone, 0.5f);
  }
  // Handrail of the gallery balustrade.
  const float rail = L::galleryY + 0.9f, cx = L::courtX, cz = L::courtZ;
  b.box({{-cx, rail, cz - 0.1f}, {cx, rail + 0.1f, cz + 0.1f}}, kStone);
  b.box({{-cx, rail, -cz - 0.1f}, {cx, rail + 0.1f, -cz + 0.1f}}, kStone);
  b.box({{cx - 0.1f, rail, -cz}, {cx + 0.1f, rail + 0.1f, cz}}, kStone);
  b.box({{-cx - 0.1f, rail, -cz}, {-cx + 0.1f, rail + 0.1f, cz}}, kStone);
  return b.take();
}

// Leaves on a transparent card: pointed ellipses along a rib, opaque inside (alpha 1), clear outside
// (alpha 0), so an alpha-masked card shows only the leaves.
Texture leafTexture() {
  Texture tex;
  tex.name = "leaves";
  const uint32_t size = 256;
  Texture::Level level{size, size, std::vector<uint8_t>(size_t(size) * size * 4)};
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const float u = (float(x) + 0.5f) / float(size), v = (float(y) + 0.5f) / float(size);
      // Five leaves side by side across u, each from v = 0.05 to 0.95, widest in the middle.
      const float cell = u * 5.0f, across = (cell - std::floor(cell) - 0.5f) * 2.0f;
      const float along = (v - 0.05f) / 0.9f;
      const float halfWidth = along > 0 && along < 1 ? 0.9f * std::sin(kPi * along) * (1.0f - 0.3f * along) : 0.0f;
      const bool inside = std::abs(across) < halfWidth;
      const float shade = 0.75f + 0.25f * fbm(u, v, 16, 71) - (std::abs(across) < 0.06f ? 0.2f : 0.0f);  // the rib
      const Vec3 c = mix(Vec3{0.12f, 0.32f, 0.08f}, Vec3{0.3f, 0.5f, 0.12f}, float(int(cell) % 3) / 2.0f) * shade;
      uint8_t* p = &level.rgba[(size_t(y) * size + x) * 4];
      p[0] = uint8_t(std::clamp(c.x, 0.0f, 1.0f) * 255.0f + 0.5f);
      p[1] = uint8_t(std::clamp(c.y, 0.0f, 1.0f) * 255.0f + 0.5f);
      p[2] = uint8_t(std::clamp(c.z, 0.0f, 1.0f) * 255.0f + 0.5f);
      p[3] = inside ? 255 : 0;
    }
  tex.mips.push_back(std::move(level));
  tex.generateMips();
  return tex;
}

// A potted plant: a closed terracotta pot (bottom, wall, rim, inner wall, soil) and a fan of curved
// leaf cards rising from it, alpha-masked.
Mesh plantMesh(uint32_t seed) {
  MeshBuilder b("plant");
  // The pot's profile (radius, height), traversed so that every face points out of the clay.
  const Vec2 corners[] = {{0.0f, 0.0f}, {0.28f, 0.0f}, {0.4f, 0.6f}, {0.34f, 0.6f}, {0.3f, 0.5f}, {0.0f, 0.5f}};
  constexpr int kSegments = 5, kRingsPerSegment = 3;
  b.lathe({0, 0, 0}, 32, kSegments * kRingsPerSegment, [&](float v) {
    const float at = std::min(v * float(kSegments), float(kSegments) - 1e-4f);
    const int k = int(at);
    const float f = at - float(k);
    return Vec2{corners[k].x + (corners[k + 1].x - corners[k].x) * f, corners[k].y + (corners[k + 1].y - corners[k].y) * f};
  }, kTerracotta);
  // Leaf cards: each from the soil outwards and up, arching over, turned about the stem.
  const int cards = 12;
  for (int c = 0; c < cards; ++c) {
    const float turn = 2.0f * kPi * (float(c) + 0.3f * float(hash2(c, 1, seed) % 100) / 100.0f) / float(cards);
    const float lean = 0.35f + 0.5f * float(hash2(c, 2, seed) % 100) / 100.0f;  // radians from vertical
    const float length = 0.9f + 0.5f * float(hash2(c, 3, seed) % 100) / 100.0f, width = 0.45f;
    const Vec3 out{std::cos(turn), 0, std::sin(turn)}, side{-std::sin(turn), 0, std::cos(turn)};
    b.surface(2, 6, [&](float u, float v) {
      // v along the card from the stem; the arch bends it down as it goes out.
      const float bend = lean + 1.1f * v * v;
      const Vec3 spine = out * (std::sin(bend) * length * v) + Vec3{0, 0.5f + std::cos(bend) * length * v, 0};
      return spine + side * ((u - 0.5f) * width);
    }, kLeaves, {1, 1});
  }
  return b.take();
}

// Column positions around the court's rectangle: every `step` along the long sides, and the
// positions in between the corners on the short sides.
std::vector<Vec3> colonnade(float step) {
  using L = AtriumLayout;
  std::vector<Vec3> out;
  const int along = int(std::lround(2 * L::courtX / step));
  for (int i = 0; i <= along; ++i) {
    const float x = -L::courtX + float(i) * step;
    out.push_back({x, 0, L::courtZ});
    out.push_back({x, 0, -L::courtZ});
  }
  for (float z : {-2.5f, 0.0f, 2.5f}) {
    out.push_back({L::courtX, 0, z});
    out.push_back({-L::courtX, 0, z});
  }
  return out;
}

// The atrium moves (SPEC §9): its banners ripple in the wind, a travelling wave from two morph targets
// (sin and cos of the phase along the cloth, weighted cos(wt) - 1 and -sin(wt), so that the hem moves
// by sin(phase - wt) - sin(phase)), and its plants sway on a two-joint skin (the pot rigid, the leaves
// bending more the higher they are). At time 0 every weight and joint is at rest. 10 s of keys.
constexpr float kAtriumSeconds = 10.0f;

AnimationSampler keysOver(float seconds, uint32_t keys, uint32_t width, const std::function<void(float, float*)>& value) {
  AnimationSampler s;
  s.width = width;
  for (uint32_t k = 0; k < keys; ++k) {
    const float t = seconds * float(k) / float(keys - 1);
    s.times.push_back(t);
    s.values.resize(s.values.size() + width);
    value(t, &s.values[s.values.size() - width]);
  }
  return s;
}

void animateAtrium(Scene& scene, const std::vector<uint32_t>& banners, const std::vector<uint32_t>& plants) {
  SceneAnimation& anim = scene.animation;
  Animation wind;
  wind.name = "wind";
  wind.end = kAtriumSeconds;
  const auto addNode = [&](AnimationNode node) {
    anim.nodes.push_back(std::move(node));
    return uint32_t(anim.nodes.size() - 1);
  };
  for (size_t b = 0; b < banners.size(); ++b) {
    const Instance& inst = scene.instances[banners[b]];
    const Mesh& mesh = scene.meshes[inst.mesh];
    MeshDeformation d;
    d.mesh = inst.mesh;
    d.instance = banners[b];
    d.restPositions = mesh.positions;
    d.restNormals = mesh.normals;
    MeshDeformation::Target sinWave, cosWave;
    const float omega = 2 * kPi / (2.2f + 0.25f * float(b % 4)), k = 2 * kPi * 0.8f, amplitude = 0.22f;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      const Vec3 p = mesh.positions[v];
      const float down = std::clamp(-p.y / 3.6f, 0.0f, 1.0f), a = amplitude * down * down;
      const float phase = k * p.x + 2.5f * down, side = mesh.normals.empty() || mesh.normals[v].z >= 0 ? 1.0f : -1.0f;
      // z moves by a sin(phase) (and cos); the normal tilts by the field's slope along x and y.
      sinWave.positions.push_back({0, 0, a * std::sin(phase)});
      cosWave.positions.push_back({0, 0, a * std::cos(phase)});
      const float dadY = -amplitude * 2 * down / 3.6f, dphaseY = -2.5f / 3.6f;
      sinWave.normals.push_back(Vec3{-a * k * std::cos(phase), -(dadY * std::sin(phase) + a * std::cos(phase) * dphaseY), 0} * side);
      cosWave.normals.push_back(Vec3{a * k * std::sin(phase), -(dadY * std::cos(phase) - a * std::sin(phase) * dphaseY), 0} * side);
    }
    d.targets = {std::move(sinWave), std::move(cosWave)};
    AnimationNode node;
    node.weights = {0, 0};
    d.node = addNode(node);
    wind.samplers.push_back(keysOver(kAtriumSeconds, 161, 2, [omega](float t, float* w) {
      w[0] = std::cos(omega * t) - 1, w[1] = -std::sin(omega * t);
    }));
    wind.channels.push_back({uint32_t(wind.samplers.size() - 1), d.node, AnimationPath::Weights});
    anim.deformations.push_back(std::move(d));
  }
  for (size_t p = 0; p < plants.size(); ++p) {
    Instance& inst = scene.instances[plants[p]];
    const Mat3x4 placement = inst.objectToWorld;
    MeshDeformation d;
    d.mesh = uint32_t(scene.meshes.size());
    scene.meshes.push_back(scene.meshes[inst.mesh]);  // skinned in world space: a mesh per plant
    inst.mesh = d.mesh;
    inst.objectToWorld = Mat3x4::identity();
    d.instance = plants[p];
    const Mesh& mesh = scene.meshes[d.mesh];
    d.restPositions = mesh.positions;
    d.restNormals = mesh.normals;
    d.restTangents = mesh.tangents;
    AnimationNode root, stem;
    root.local.hasMatrix = true;
    root.local.matrix = placement;
    const uint32_t rootNode = addNode(root);
    stem.parent = rootNode;
    stem.local.translation = {0, 0.5f, 0};
    const uint32_t stemNode = addNode(stem);
    d.node = rootNode;
    d.skin = uint32_t(anim.skins.size());
    anim.skins.push_back({"plant " + std::to_string(p), {rootNode, stemNode},
                          {placement.inverse(), (placement * Mat3x4::translation({0, 0.5f, 0})).inverse()}});
    d.influences = 4;
    for (const Vec3& v : mesh.positions) {
      const float bend = std::clamp((v.y - 0.6f) / 0.9f, 0.0f, 1.0f);
      d.joints.insert(d.joints.end(), {1, 0, 0, 0});
      d.weights.insert(d.weights.end(), {bend, 1 - bend, 0, 0});
    }
    const float omega = 2 * kPi / (3.0f + 0.4f * float(p % 5)), heading = float(p) * 1.3f;
    const Vec3 axis{std::cos(heading), 0, std::sin(heading)};
    wind.samplers.push_back(keysOver(kAtriumSeconds, 161, 4, [=](float t, float* q) {
      const float half = 0.5f * 0.14f * std::sin(omega * t);
      q[0] = axis.x * std::sin(half), q[1] = 0, q[2] = axis.z * std::sin(half), q[3] = std::cos(half);
    }));
    wind.channels.push_back({uint32_t(wind.samplers.size() - 1), stemNode, AnimationPath::Rotation});
    anim.deformations.push_back(std::move(d));
  }
  for (AnimationSampler& sampler : wind.samplers) sampler.interpolation = Interpolation::Linear;
  anim.animations.push_back(std::move(wind));
  anim.instanceNode.assign(scene.instances.size(), kNoNode);  // the instances stay; their vertices move
  scene.dropUnusedMeshes();  // the plants' shared meshes, copied per plant
  poseScene(scene, 0.0);
}

Scene atriumScene() {
  using L = AtriumLayout;
  Scene scene;
  scene.name = "atrium";

  // Textures: marble tiles, sandstone, plaster, and three banner cloths.
  scene.textures.push_back(makeTexture("marble tiles", 256, [](float u, float v) {
    const bool dark = (int(u * 2) + int(v * 2)) % 2 == 1;
    const float vein = fbm(u, v, 4, 11);
    const Vec3 base = dark ? Vec3{0.32f, 0.28f, 0.26f} : Vec3{0.82f, 0.78f, 0.7f};
    return mix(base, base * 0.7f, std::pow(std::abs(std::sin((u + vein) * 12.0f)), 8.0f));
  }));
  scene.textures.push_back(makeTexture("sandstone", 256, [](float u, float v) {
    const float n = fbm(u, v, 8, 23);
    return mix(Vec3{0.62f, 0.52f, 0.4f}, Vec3{0.8f, 0.7f, 0.55f}, n);
  }));
  scene.textures.push_back(makeTexture("plaster", 128, [](float u, float v) {
    const float n = fbm(u, v, 4, 37);
    return mix(Vec3{0.72f, 0.66f, 0.58f}, Vec3{0.84f, 0.8f, 0.72f}, n);
  }));
  const Vec3 cloth[3] = {{0.6f, 0.08f, 0.06f}, {0.08f, 0.4f, 0.12f}, {0.08f, 0.14f, 0.5f}};
  for (int i = 0; i < 3; ++i)
    scene.textures.push_back(makeTexture("banner cloth " + std::to_string(i), 128, [&](float u, float v) {
      const bool stripe = std::abs(u - 0.5f) > 0.38f || std::fmod(v * 6.0f, 1.0f) < 0.06f;
      const Vec3 gold{0.75f, 0.6f, 0.2f};
      return (stripe ? gold : cloth[i]) * (0.85f + 0.15f * fbm(u, v, 16, 51 + uint32_t(i)));
    }));
  scene.textures.push_back(makeTexture("terracotta", 128, [](float u, float v) {
    return mix(Vec3{0.55f, 0.25f, 0.14f}, Vec3{0.7f, 0.36f, 0.2f}, fbm(u, v, 8, 61));
  }));
  scene.textures.push_back(leafTexture());
  const char* names[kMaterialCount] = {"tiles",       "stone",      "plaster",   "banner red",
                                       "banner green", "banner blue", "terracotta", "leaves"};
  for (uint32_t i = 0; i < kMaterialCount; ++i) {
    Material m;
    m.name = names[i];
    m.baseColorTexture.index = int32_t(i);
    m.twoSided = (i >= kBannerRed && i <= kBannerBlue) || i == kLeaves;  // cloth and leaves: seen from both sides
    if (i == kLeaves) m.alphaMode = AlphaMode::Mask;  // cut out of their cards by the texture's alpha
    if (i == kTiles) {
      m.roughness = 0.35f;  // polished marble
      m.specular = 1.0f;
    }
    scene.materials.push_back(m);
  }

  // Meshes: one per distinct shape; every mesh is used by instances.
  enum : uint32_t { kTile, kGroundColumn, kUpperColumn, kGroundArch, kUpperArch, kBaluster, kWalls, kBanner0 };
  const float step = 2.8f;
  scene.meshes.push_back(tileMesh());
  scene.meshes.push_back(columnMesh("ground column", 0.35f, L::groundHeight));
  scene.meshes.push_back(columnMesh("upper column", 0.28f, L::upperHeight));
  // Each arch springs a radius below its capitals, so its crown meets the slab above.
  const float groundRise = 0.5f * (step - 0.7f), upperRise = 0.5f * (step - 0.56f);
  scene.meshes.push_back(archMesh("ground arch", step - 0.7f, step / 2, groundRise,
                                  L::galleryY - 0.3f - L::groundHeight + groundRise, 0.7f));
  scene.meshes.push_back(archMesh("upper arch", step - 0.56f, step / 2, upperRise,
                                  L::roofY - 0.3f - (L::galleryY + L::upperHeight) + upperRise, 0.56f));
  scene.meshes.push_back(balusterMesh());
  scene.meshes.push_back(wallsMesh());
  // One mesh per banner: each deforms on its own (animateAtrium).
  for (uint32_t i = 0; i < 10; ++i) scene.meshes.push_back(bannerMesh(kBannerRed + i % 3, 1.6f, 3.6f, 17 * (i % 6) + 3));
  const uint32_t kPlant0 = uint32_t(scene.meshes.size());
  for (uint32_t i = 0; i < 3; ++i) scene.meshes.push_back(plantMesh(101 + 7 * i));

  uint32_t custom = 0;
  auto place = [&](uint32_t mesh, const Mat3x4& xf) { scene.instances.push_back({mesh, xf, custom++, 0xFF}); };

  // Floor tiles: 1 m tiles over the whole interior.
  const int tilesX = int(2 * (L::courtX + L::aisle)), tilesZ = int(2 * (L::courtZ + L::aisle));
  for (int z = 0; z < tilesZ; ++z)
    for (int x = 0; x < tilesX; ++x)
      place(kTile, Mat3x4::translation({-(L::courtX + L::aisle) + float(x), 0, -(L::courtZ + L::aisle) + float(z)}));
  place(kWalls, Mat3x4::identity());

  // Columns on both floors, and an arch over every gap between neighbouring columns.
  const std::vector<Vec3> columns = colonnade(step);
  for (const Vec3& c : columns) {
    place(kGroundColumn, Mat3x4::translation(c));
    place(kUpperColumn, Mat3x4::translation(c + Vec3{0, L::galleryY, 0}));
  }
  const Mat3x4 quarterTurn = Mat3x4::rotation({0, 1, 0}, kPi / 2);
  auto archesAlong = [&](uint32_t mesh, float springY, float archSpan) {
    for (float z : {L::courtZ, -L::courtZ})
      for (float x = -L::courtX + archSpan / 2; x < L::courtX; x += archSpan)
        place(mesh, Mat3x4::translation({x, springY, z}));
    for (float x : {L::courtX, -L::courtX})
      for (float z : {-3.75f, -1.25f, 1.25f, 3.75f})
        place(mesh, Mat3x4::translation({x, springY, z}) * quarterTurn * Mat3x4::scale({2.5f / step, 1, 1}));
  };
  archesAlong(kGroundArch, L::groundHeight - groundRise, step);
  archesAlong(kUpperArch, L::galleryY + L::upperHeight - upperRise, step);

  // Balusters along the gallery edge, between the columns.
  for (float z : {L::courtZ, -L::courtZ})
    for (float x = -L::courtX + 0.45f; x < L::courtX - 0.3f; x += 0.35f) {
      const float toColumn = std::abs(std::remainder(x + L::courtX, step));
      if (toColumn > 0.4f) place(kBaluster, Mat3x4::translation({x, L::galleryY, z}));
    }
  for (float x : {L::courtX, -L::courtX})
    for (float z = -L::courtZ + 0.45f; z < L::courtZ - 0.3f; z += 0.35f) {
      const float toColumn = std::abs(std::remainder(z + L::courtZ, 2.5f));
      if (toColumn > 0.4f) place(kBaluster, Mat3x4::translation({x, L::galleryY, z}));
    }

  // Banners hanging from the gallery handrail into the court, in the middle of alternate bays.
  int banner = 0;
  std::vector<uint32_t> banners, plants;
  for (float z : {L::courtZ - 0.15f, -L::courtZ + 0.15f})
    for (int bay = 1; bay < 10; bay += 2, ++banner) {
      const float x = -L::courtX + (float(bay) + 0.5f) * step;
      const Mat3x4 facing = z > 0 ? Mat3x4::rotation({0, 1, 0}, kPi) : Mat3x4::identity();
      banners.push_back(uint32_t(scene.instances.size()));
      place(kBanner0 + uint32_t(banner), Mat3x4::translation({x, L::galleryY + 1.0f, z}) * facing);
    }

  // Potted plants in the court, in front of alternate bays, and at its two ends.
  int plant = 0;
  for (float z : {L::courtZ - 1.0f, -L::courtZ + 1.0f})
    for (int bay = 0; bay < 10; bay += 2, ++plant) {
      plants.push_back(uint32_t(scene.instances.size()));
      place(kPlant0 + uint32_t(plant % 3),
            Mat3x4::translation({-L::courtX + (float(bay) + 0.5f) * step, 0, z}) * Mat3x4::rotation({0, 1, 0}, float(plant)));
    }
  for (float x : {L::courtX - 1.2f, -L::courtX + 1.2f}) {
    plants.push_back(uint32_t(scene.instances.size()));
    place(kPlant0 + uint32_t(plant++ % 3), Mat3x4::translation({x, 0, 0}));
  }
  animateAtrium(scene, banners, plants);

  scene.sun.direction = normalize(Vec3{0.35f, 1.0f, 0.22f});
  scene.sun.color = {3.2f, 3.0f, 2.7f};
  scene.environment.color = {0.22f, 0.26f, 0.34f};
  scene.camera = {{-12.0f, 1.7f, 0.4f}, {8.0f, 4.4f, -0.6f}, {0, 1, 0}, 65.0f};
  return scene;
}


// ---- materials ----

// A sphere of radius 1 at the origin with outward normals, and tangents along its parallels (for
// anisotropic materials).
Mesh sphereMesh(const std::string& name, uint32_t material) {
  MeshBuilder b(name);
  const float pi = 3.14159265358979f;
  b.surface(64, 32, [pi](float u, float v) {
    const float theta = pi * (1 - v), phi = 2 * pi * u;
    return Vec3{std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
  }, material);
  Mesh mesh = b.take();
  mesh.normals = mesh.positions;
  for (const Vec3& p : mesh.positions) {
    const float r = std::sqrt(p.x * p.x + p.z * p.z);
    mesh.tangents.push_back(r > 1e-6f ? Vec4{-p.z / r, 0, p.x / r, 1} : Vec4{1, 0, 0, 1});
  }
  return mesh;
}

// A row of spheres, one per kind of material the path tracer has, on a grey floor before a backdrop:
// glass (a tinted volume), car paint (clearcoat over a metallic flake base), cloth (sheen), an
// iridescent coating, brushed (anisotropic) metal and rough gold. The README's gallery and the
// heavy-material benchmark render it.
Scene materialsScene() {
  Scene scene;
  scene.name = "materials";
  Material floor;
  floor.name = "floor";
  floor.baseColorFactor = {0.45f, 0.45f, 0.45f, 1};
  floor.specular = 1.0f;
  floor.roughness = 0.6f;
  Material glass;
  glass.name = "glass";
  glass.baseColorFactor = {1, 1, 1, 1};
  glass.specular = 1.0f;
  glass.roughness = 0.0f;
  glass.transmission = 1.0f;
  glass.thickness = 2.0f;
  glass.attenuationColor = {0.55f, 0.8f, 0.95f};
  glass.attenuationDistance = 2.0f;
  Material paint;
  paint.name = "car paint";
  paint.baseColorFactor = {0.6f, 0.04f, 0.03f, 1};
  paint.metallic = 0.4f;
  paint.roughness = 0.45f;
  paint.specular = 1.0f;
  paint.clearcoat = 1.0f;
  paint.clearcoatRoughness = 0.03f;
  Material cloth;
  cloth.name = "cloth";
  cloth.baseColorFactor = {0.05f, 0.08f, 0.3f, 1};
  cloth.roughness = 1.0f;
  cloth.specular = 0.3f;
  cloth.sheenColor = {0.9f, 0.75f, 0.95f};
  cloth.sheenRoughness = 0.35f;
  Material film;
  film.name = "iridescent";
  film.baseColorFactor = {0.55f, 0.55f, 0.6f, 1};
  film.metallic = 1.0f;
  film.roughness = 0.15f;
  film.specular = 1.0f;
  film.iridescence = 1.0f;
  film.iridescenceIor = 1.3f;
  film.iridescenceThicknessMax = 420.0f;
  Material brushed;
  brushed.name = "brushed steel";
  brushed.baseColorFactor = {0.9f, 0.9f, 0.92f, 1};
  brushed.metallic = 1.0f;
  brushed.roughness = 0.3f;
  brushed.specular = 1.0f;
  brushed.anisotropyStrength = 0.8f;
  Material gold;
  gold.name = "gold";
  gold.baseColorFactor = {1.0f, 0.72f, 0.3f, 1};
  gold.metallic = 1.0f;
  gold.roughness = 0.5f;
  gold.specular = 1.0f;
  scene.materials = {floor, glass, paint, cloth, film, brushed, gold};

  MeshBuilder ground("floor");
  ground.quad({-30, 0, 30}, {30, 0, 30}, {30, 0, -30}, {-30, 0, -30}, 0, {60, 60});
  ground.quad({-30, 0, -6}, {30, 0, -6}, {30, 20, -6}, {-30, 20, -6}, 0, {60, 20});  // backdrop
  scene.meshes.push_back(ground.take());
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  for (uint32_t m = 1; m < scene.materials.size(); ++m) {
    scene.meshes.push_back(sphereMesh(scene.materials[m].name, m));
    const float x = (float(m) - 3.5f) * 2.3f;
    scene.instances.push_back({m, Mat3x4::translation({x, 1, 0}), m, 0xFF});
  }
  scene.sun.direction = normalize(Vec3{-0.4f, 0.8f, 0.6f});
  scene.sun.color = {2.6f, 2.5f, 2.3f};
  scene.environment.color = {0.35f, 0.4f, 0.5f};
  scene.camera = {{0, 2.6f, 8.0f}, {0, 0.9f, 0}, {0, 1, 0}, 42.0f};
  return scene;
}

// N copies of the atrium side by side along x, sharing its meshes: N times the instances and triangles.
Scene atriumCopies(int copies) {
  Scene one = atriumScene();
  Scene scene = one;
  scene.name = "atrium:" + std::to_string(copies);
  scene.instances.clear();
  const float pitch = 2 * (AtriumLayout::courtX + AtriumLayout::aisle) + 1.0f;
  uint32_t custom = 0;
  for (int c = 0; c < copies; ++c)
    for (Instance i : one.instances) {
      i.objectToWorld = Mat3x4::translation({float(c) * pitch, 0, 0}) * i.objectToWorld;
      i.customIndex = custom++;
      scene.instances.push_back(i);
    }
  // The copies share the first's moving meshes (which move in place: none follows a node).
  scene.animation.instanceNode.assign(scene.instances.size(), kNoNode);
  return scene;
}

// ---- lamps:N ----
// A long closed hall (24 m x 96 m, 8 m high) lit only by N small emissive quads (two triangles each)
// on its ceiling and walls, of many colours and sizes and powers spread over three orders of
// magnitude, with rows of pillars that shadow them: the many-light scene that light selection is
// measured on (rtwave-bench --only convergence). Most lamps are far from any one point, as in a
// street or a station: what a light tree is for.
Scene lampsScene(int count) {
  Scene scene;
  scene.name = "lamps:" + std::to_string(count);
  constexpr float w = 12, d = 48, h = 8;  // half-width, half-depth, height
  Material wall;
  wall.name = "plaster";
  wall.baseColorFactor = {0.62f, 0.6f, 0.56f, 1};
  wall.roughness = 0.9f;
  Material floor;
  floor.name = "polished floor";
  floor.baseColorFactor = {0.35f, 0.33f, 0.3f, 1};
  floor.roughness = 0.3f;
  scene.materials = {wall, floor};
  constexpr uint32_t kPalette = 32;
  for (uint32_t k = 0; k < kPalette; ++k) {
    Material lamp;
    lamp.name = "lamp " + std::to_string(k);
    lamp.baseColorFactor = {0.8f, 0.8f, 0.8f, 1};
    const float hue = float(hash2(int(k), 3, 11) % 1000) / 1000.0f * 2 * kPi;
    const Vec3 tint{0.6f + 0.4f * std::cos(hue), 0.6f + 0.4f * std::cos(hue - 2.1f), 0.6f + 0.4f * std::cos(hue + 2.1f)};
    const float strength = 0.15f * std::pow(10.0f, 3.0f * float(k % 8) / 7.0f);  // 0.15 .. 150
    lamp.emissive = tint * strength;
    scene.materials.push_back(lamp);
  }
  MeshBuilder room("hall");
  room.quad({-w, 0, d}, {w, 0, d}, {w, 0, -d}, {-w, 0, -d}, 1, {2 * w, 2 * d});        // floor, facing up
  room.quad({-w, h, -d}, {w, h, -d}, {w, h, d}, {-w, h, d}, 0, {2 * w, 2 * d});        // ceiling
  room.quad({-w, 0, -d}, {w, 0, -d}, {w, h, -d}, {-w, h, -d}, 0, {2 * w, h});          // back, facing +z
  room.quad({w, 0, d}, {-w, 0, d}, {-w, h, d}, {w, h, d}, 0, {2 * w, h});              // front, facing -z
  room.quad({-w, 0, d}, {-w, 0, -d}, {-w, h, -d}, {-w, h, d}, 0, {2 * d, h});          // left, facing +x
  room.quad({w, 0, -d}, {w, 0, d}, {w, h, d}, {w, h, -d}, 0, {2 * d, h});              // right, facing -x
  for (int px = -1; px <= 1; ++px)
    for (int pz = -7; pz <= 7; ++pz)
      room.box({{float(px) * 6 - 0.5f, 0, float(pz) * 6 - 0.5f}, {float(px) * 6 + 0.5f, h, float(pz) * 6 + 0.5f}}, 0);
  room.box({{-3.5f, 0, 37.5f}, {-1.5f, 1.2f, 39.5f}}, 0);
  room.box({{2, 0, 32}, {4.5f, 2.5f, 33.5f}}, 0);
  scene.meshes.push_back(room.take());
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});

  // Each lamp a square of half-size s centred at c, facing n = cross(t, b), just off its surface.
  MeshBuilder lamps("lamps");
  const auto unit = [](int i, int salt) { return float(hash2(i, salt, 5) & 0xFFFF) / 65536.0f; };
  for (int i = 0; i < count; ++i) {
    const float s = 0.05f + 0.2f * unit(i, 1);
    const float a = unit(i, 2), b = unit(i, 3);
    const uint32_t side = hash2(i, 4, 5) % 8;  // half on the ceiling, the rest on the four walls
    Vec3 c, t, bt;
    if (side < 4) {
      c = {(2 * a - 1) * (w - 0.5f), h - 0.01f, (2 * b - 1) * (d - 0.5f)}, t = {1, 0, 0}, bt = {0, 0, 1};
    } else if (side == 4) {
      c = {-w + 0.01f, 1 + a * (h - 2), (2 * b - 1) * (d - 0.5f)}, t = {0, 1, 0}, bt = {0, 0, 1};
    } else if (side == 5) {
      c = {w - 0.01f, 1 + a * (h - 2), (2 * b - 1) * (d - 0.5f)}, t = {0, 0, 1}, bt = {0, 1, 0};
    } else if (side == 6) {
      c = {(2 * b - 1) * (w - 0.5f), 1 + a * (h - 2), -d + 0.01f}, t = {1, 0, 0}, bt = {0, 1, 0};
    } else {
      c = {(2 * b - 1) * (w - 0.5f), 1 + a * (h - 2), d - 0.01f}, t = {0, 1, 0}, bt = {1, 0, 0};
    }
    const uint32_t material = 2 + hash2(i, 6, 5) % kPalette;
    lamps.quad(c - t * s - bt * s, c + t * s - bt * s, c + t * s + bt * s, c - t * s + bt * s, material);
  }
  scene.meshes.push_back(lamps.take());
  scene.instances.push_back({1, Mat3x4::identity(), 1, 0xFF});
  scene.sun.enabled = false;
  scene.environment.intensity = 0;
  scene.camera = {{0, 3.5f, d - 0.5f}, {0, 2.5f, 0}, {0, 1, 0}, 70.0f};
  return scene;
}

// ---- terrain:N ----
// One heightfield mesh of about N unique triangles (a k x k grid of quads, 2k^2 >= N), 200 m across,
// of rolling hills from a few octaves of waves, under the sun: the unique-geometry scale scene, whose
// triangles all sit in one BLAS.
Scene terrainScene(int triangles) {
  Scene scene;
  scene.name = "terrain:" + std::to_string(triangles);
  Material grass;
  grass.name = "grass";
  grass.baseColorFactor = {0.32f, 0.42f, 0.18f, 1};
  grass.roughness = 0.85f;
  scene.materials.push_back(grass);
  int k = 1;
  while (2 * int64_t(k) * k < triangles) ++k;
  constexpr float kHalf = 100;
  const auto height = [](float x, float z) {
    return 6.0f * std::sin(0.031f * x) * std::cos(0.027f * z) + 2.0f * std::sin(0.11f * x + 0.7f * std::cos(0.05f * z)) +
           0.4f * std::sin(0.53f * z + 0.3f * x);
  };
  MeshBuilder b("terrain");
  b.surface(k, k, [&](float u, float v) {
    const float x = (2 * u - 1) * kHalf, z = (1 - 2 * v) * kHalf;
    return Vec3{x, height(x, z), z};
  }, 0, {40, 40});
  scene.meshes.push_back(b.take());
  scene.instances.push_back({0, Mat3x4::identity(), 0, 0xFF});
  scene.sun.direction = normalize(Vec3{-0.5f, 0.6f, 0.4f});
  scene.sun.color = {3.0f, 2.9f, 2.7f};
  scene.environment.color = {0.35f, 0.45f, 0.6f};
  scene.camera = {{-60, 28, 70}, {10, 0, -10}, {0, 1, 0}, 50.0f};
  return scene;
}

int parseCount(std::string_view name, std::string_view prefix, int max) {
  const std::string_view digits = name.substr(prefix.size());
  int n = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
  if (ec != std::errc() || end != digits.data() + digits.size() || n < 1 || n > max)
    throw SceneError("scene \"" + std::string(name) + "\": " + std::string(prefix) + "N needs a whole number N from 1 to " +
                     std::to_string(max));
  return n;
}

}  // namespace

bool isProceduralScene(std::string_view name) {
  return name == "triangle" || name == "atrium" || name == "materials" || name.rfind("cubes:", 0) == 0 ||
         name.rfind("atrium:", 0) == 0 || name.rfind("lamps:", 0) == 0 || name.rfind("terrain:", 0) == 0;
}

Scene makeProceduralScene(std::string_view name) {
  if (name == "triangle") return triangleScene();
  if (name == "atrium") return atriumScene();
  if (name == "materials") return materialsScene();
  if (name.rfind("cubes:", 0) == 0) return cubesScene(parseCount(name, "cubes:", 64));
  if (name.rfind("atrium:", 0) == 0) return atriumCopies(parseCount(name, "atrium:", 64));
  if (name.rfind("lamps:", 0) == 0) return lampsScene(parseCount(name, "lamps:", 1 << 20));
  if (name.rfind("terrain:", 0) == 0) return terrainScene(parseCount(name, "terrain:", 1 << 26));
  throw SceneError("unknown scene \"" + std::string(name) +
                   "\": built-in scenes are triangle, cubes:N (1 <= N <= 64), atrium, atrium:N (N copies), materials, lamps:N (N lamps, "
                   "1 <= N <= 1048576) and terrain:N (one mesh of about N triangles, 1 <= N <= 67108864); or give a .gltf, .glb "
                   "or .obj file");
}

}  // namespace rtwave
