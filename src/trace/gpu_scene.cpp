#include "rtwave/trace/gpu_scene.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <numeric>

#include "accel/light_tree.h"
#include "gpu/commands.h"
#include "materials/albedo_tables.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave/error.h"
#include "rtwave_wgsl.h"
#include "trace/gpu_deform.h"

namespace rtwave {

namespace {

constexpr uint32_t kGroupSize = 256;  // GROUP_SIZE in tlas_build.wgsl
constexpr uint32_t kSortBlock = 2048;  // SORT_BLOCK in tlas_build.wgsl
constexpr uint32_t kSortGroup = 64;    // SORT_GROUP
constexpr uint32_t kInstanceRows = 7;
constexpr uint32_t kNodeRows = 4;

// Mirrors struct BuildPass in tlas_build.wgsl.
struct BuildPassParams {
  uint32_t instanceCount, paddedCount, k, j, level, clusterWord, instanceRow, heightCap;
  uint32_t plocSlot, nodeCount, wideRow, motionRow;
};

constexpr uint32_t kPlocGroup = 64;    // PLOC_GROUP in tlas_build.wgsl
constexpr uint32_t kPlocChunk = 2048;  // PLOC_CHUNK

// PLOC rounds spread over the device (four dispatches each) before one workgroup runs the rest: as
// many as it takes, at the ~15% of the clusters a round merges (measured on the built-in scenes,
// 0.80-0.85 kept per round), to come down to one block. Fewer or more only move work between the two
// ways; the tree is the same.
uint32_t plocSpreadRounds(uint32_t n) {
  uint32_t rounds = 0;
  for (double count = n; count > kPlocChunk && rounds < 64; count *= 0.85) ++rounds;
  return rounds;
}

uint32_t floatBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

void appendBox(std::vector<uint32_t>& words, const Aabb& box) {
  const bool empty = box.empty();
  for (int row = 0; row < 2; ++row) {
    for (int a = 0; a < 3; ++a)
      words.push_back(floatBits(empty ? (row == 0 ? kEmptyLo : kEmptyHi) : (row == 0 ? box.lo[a] : box.hi[a])));
    words.push_back(0);
  }
}

void checkBinding(const gpu::Device& device, uint64_t bytes, const std::string& what) {
  const uint64_t limit = device.limits().maxStorageBufferBindingSize;
  if (bytes > limit)
    throw Error("the scene's " + what + " need " + std::to_string(bytes) + " bytes, over the device's " +
                "maxStorageBufferBindingSize of " + std::to_string(limit) + " (adapter " +
                device.adapterInfo().name() + ")");
}

constexpr double kPi = 3.14159265358979;

float luminance(Vec3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

// A running sum of `weights`, normalized to end at 1, as count + 1 float words (0 first); uniform
// when every weight is 0. Returns the sum.
double appendCdf(std::vector<uint32_t>& words, const std::vector<double>& weights) {
  double total = 0;
  for (double w : weights) total += w;
  words.push_back(floatBits(0.0f));
  double run = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    run += total > 0 ? weights[i] : 1.0;
    const double denominator = total > 0 ? total : double(weights.size());
    words.push_back(floatBits(i + 1 == weights.size() ? 1.0f : float(run / denominator)));
  }
  return total;
}

// Every triangle with an emissive material, in every instance, as (instance, primitive) in that
// order, with a CDF by power (luminance of the emission x world area x pi, twice for two-sided) and
// the light tree over them (src/accel/light_tree.h): 12 words a node, then each triangle's trail.
// Powers and bounds use the instances as loaded; setInstances and setPose do not update them (the
// tree's importance has a floor, so emitters that moved are still chosen, less well). The tree is
// left out, with a note, where it would take more than `budget` bytes. Returns the total power.
double packEmissiveTriangles(const Scene& scene, GpuSceneInfo& info, std::vector<uint32_t>& words, uint64_t budget,
                             std::vector<std::string>& notes) {
  std::vector<uint32_t> pairs;
  std::vector<double> power;
  std::vector<LightBounds> bounds;
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    const Mesh& mesh = scene.meshes[inst.mesh];
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const uint32_t m = t < mesh.triangleMaterial.size() ? mesh.triangleMaterial[t] : 0;
      if (m >= scene.materials.size() || !scene.materials[m].emits()) continue;
      const Material& mat = scene.materials[m];
      const Vec3 p0 = inst.objectToWorld.transformPoint(mesh.positions[mesh.indices[3 * t]]);
      const Vec3 p1 = inst.objectToWorld.transformPoint(mesh.positions[mesh.indices[3 * t + 1]]);
      const Vec3 p2 = inst.objectToWorld.transformPoint(mesh.positions[mesh.indices[3 * t + 2]]);
      const double area = 0.5 * double(length(cross(p1 - p0, p2 - p0)));
      const double p = double(luminance(mat.emissive)) * area * kPi * (mat.twoSided ? 2 : 1);
      if (!(p > 0) || !(p < double(FLT_MAX)) || !isFinite(p0) || !isFinite(p1) || !isFinite(p2)) continue;
      pairs.insert(pairs.end(), {uint32_t(i), uint32_t(t)});
      power.push_back(p);
      bounds.push_back(triangleLightBounds(p0, p1, p2, float(p), mat.twoSided));
    }
  }
  info.lightCount = uint32_t(power.size());
  info.lightWord = uint32_t(words.size());
  words.insert(words.end(), pairs.begin(), pairs.end());
  info.lightCdfWord = uint32_t(words.size());
  const double total = appendCdf(words, power);
  info.lightTotalPower = float(total);
  info.lightTreeWord = kNoLightTree;
  info.lightTrailWord = kNoLightTree;
  const uint64_t treeBytes = (uint64_t(2 * power.size()) * kLightTreeNodeWords + power.size()) * 4;
  if (power.empty()) return total;
  if (treeBytes > budget) {
    notes.push_back("light tree: left out (" + std::to_string(power.size()) + " emissive triangles would take " +
                    std::to_string(treeBytes) + " bytes); they are chosen by power alone");
    return total;
  }
  const LightTree tree = buildLightTree(bounds);
  info.lightTreeWord = uint32_t(words.size());
  for (const LightTree::Node& node : tree.nodes) {
    const LightBounds& b = node.bounds;
    const float phi = std::min(b.phi, FLT_MAX);
    words.insert(words.end(), {floatBits(b.bounds.lo.x), floatBits(b.bounds.lo.y), floatBits(b.bounds.lo.z), floatBits(phi),
                               floatBits(b.bounds.hi.x), floatBits(b.bounds.hi.y), floatBits(b.bounds.hi.z), floatBits(b.cosTheta),
                               floatBits(b.w.x), floatBits(b.w.y), floatBits(b.w.z),
                               node.link | (node.leaf ? kLightTreeLeaf : 0u) | (b.twoSided ? kLightTreeTwoSided : 0u)});
  }
  static_assert(kLightTreeNodeWords == 12);
  info.lightTrailWord = uint32_t(words.size());
  words.insert(words.end(), tree.trails.begin(), tree.trails.end());
  return total;
}

// How much each kind of light sends into the scene, in watts (pbrt-v4's Light::Phi), for choosing
// among them by power: the sun and directional lights over the disc of the scene's bounding sphere,
// the environment over that sphere from every direction, point and spot lights over their cones.
struct LightPowers {
  double sun = 0, environment = 0, punctual = 0, emissive = 0;
  std::vector<double> eachPunctual;
};

LightPowers lightPowers(const Scene& scene, double emissive) {
  LightPowers p;
  const Aabb world = scene.worldBounds();
  double radius = world.finite() ? 0.5 * double(length(world.extent())) : 1.0;
  if (!(radius > 0) || !std::isfinite(radius * radius)) radius = 1.0;
  const double disc = kPi * radius * radius;
  const Sun& sun = scene.sun;
  if (sun.enabled && isFinite(normalize(sun.direction))) p.sun = disc * std::max(0.0, double(luminance(sun.color)));
  const Environment& env = scene.environment;
  if (env.intensity > 0) p.environment = 4 * kPi * disc * std::max(0.0, double(luminance(env.mean())));
  for (const PunctualLight& l : scene.lights) {
    const double intensity = std::max(0.0, double(luminance(l.intensity)));
    double phi = 0;
    switch (l.type) {
      case PunctualLight::Type::Point: phi = 4 * kPi * intensity; break;
      case PunctualLight::Type::Spot:
        phi = 2 * kPi * intensity * (1 - 0.5 * (std::cos(double(l.innerConeAngle)) + std::cos(double(l.outerConeAngle))));
        break;
      case PunctualLight::Type::Directional: phi = disc * intensity; break;
    }
    p.eachPunctual.push_back(std::isfinite(phi) ? phi : 0.0);
    p.punctual += p.eachPunctual.back();
  }
  p.emissive = emissive;
  for (double* kind : {&p.sun, &p.environment, &p.punctual, &p.emissive})
    if (!std::isfinite(*kind)) *kind = double(FLT_MAX);
  return p;
}

// The kinds of light (sun, environment, punctual, emissive) as a CDF (all 0: no light), then the
// punctual lights' own CDF by power (read by rtSampleLight in rt_lights.wgsl). A kind's share is half
// its share of the power and half an equal share among the kinds present: by power alone, an
// environment estimated over the whole scene's sphere would starve a lamp that lights a closed room.
void packLightSelection(const LightPowers& p, GpuSceneInfo& info, std::vector<uint32_t>& words) {
  info.lightSelectWord = uint32_t(words.size());
  const double kinds[4] = {p.sun, p.environment, p.punctual, p.emissive};
  const double total = kinds[0] + kinds[1] + kinds[2] + kinds[3];
  const int present = int(std::count_if(kinds, kinds + 4, [](double x) { return x > 0; }));
  words.push_back(floatBits(0.0f));
  double run = 0;
  int lastPresent = -1;
  for (int k = 0; k < 4; ++k)
    if (kinds[k] > 0) lastPresent = k;
  for (int k = 0; k < 4; ++k) {
    if (kinds[k] > 0) run += 0.5 * kinds[k] / total + 0.5 / present;
    // From the last kind present on, exactly 1.
    words.push_back(floatBits(lastPresent < 0 ? 0.0f : k >= lastPresent ? 1.0f : std::min(float(run), 1.0f)));
  }
  appendCdf(words, p.eachPunctual);
}

// The environment map's texels (RGB floats) and the CDFs that importance-sample it by luminance x
// sin(theta) (pbrt's piecewise-constant 2D distribution): a marginal over rows, a conditional per row.
// The map halved (2x2 box filter) until its texels and CDFs take at most `budget` bytes.
EnvironmentMap fitEnvironmentMap(const EnvironmentMap& in, uint64_t budget, std::vector<std::string>& notes) {
  EnvironmentMap map = in;
  const auto bytes = [](const EnvironmentMap& m) { return environmentMapBytes(m.width, m.height); };
  while (!map.empty() && bytes(map) > budget && map.width > 1 && map.height > 1) {
    EnvironmentMap half;
    half.width = map.width / 2;
    half.height = map.height / 2;
    half.texels.resize(size_t(half.width) * half.height);
    for (uint32_t y = 0; y < half.height; ++y)
      for (uint32_t x = 0; x < half.width; ++x) {
        const auto at = [&](uint32_t dx, uint32_t dy) { return map.texels[size_t(2 * y + dy) * map.width + 2 * x + dx]; };
        half.texels[size_t(y) * half.width + x] = (at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1)) * 0.25f;
      }
    map = std::move(half);
  }
  if (map.width != in.width)
    notes.push_back("environment map: reduced from " + std::to_string(in.width) + "x" + std::to_string(in.height) + " to " +
                    std::to_string(map.width) + "x" + std::to_string(map.height) + " to fit the device's maxStorageBufferBindingSize");
  return map;
}

// The environment: intensity, colour and mean in the info; the map (reduced to fit `budget` bytes).
void packEnvironment(const Environment& env, GpuSceneInfo& info, std::vector<uint32_t>& words, uint64_t budget,
                     std::vector<std::string>& notes) {
  info.envIntensity = env.intensity;
  std::memcpy(info.envColor, &env.color, 12);
  const Vec3 mean = env.mean();
  std::memcpy(info.ambient, &mean, 12);
  const EnvironmentMap map = fitEnvironmentMap(env.map, budget, notes);
  info.envWidth = map.empty() ? 0 : map.width;
  info.envHeight = map.empty() ? 0 : map.height;
  info.envTexelWord = uint32_t(words.size());
  if (map.empty()) return;
  for (const Vec3& t : map.texels) words.insert(words.end(), {floatBits(t.x), floatBits(t.y), floatBits(t.z)});
  std::vector<double> rows(map.height);
  std::vector<uint32_t> conditional;
  for (uint32_t y = 0; y < map.height; ++y) {
    const double sinTheta = std::sin(3.14159265358979 * (y + 0.5) / map.height);
    std::vector<double> row(map.width);
    for (uint32_t x = 0; x < map.width; ++x) row[x] = double(luminance(map.texels[size_t(y) * map.width + x])) * sinTheta;
    rows[y] = appendCdf(conditional, row);
  }
  info.envMarginalWord = uint32_t(words.size());
  appendCdf(words, rows);
  info.envConditionalWord = uint32_t(words.size());
  words.insert(words.end(), conditional.begin(), conditional.end());
}

// One material record (kMaterialRecordWords; read by rtMaterial in rt_materials.wgsl): the factors,
// then per TextureSlot the texture index and its transform (TextureTransform::matrix), 8 words each.
void packMaterial(const Material& mat, std::vector<uint32_t>& words) {
  const size_t first = words.size();
  const uint32_t flags = (mat.twoSided ? 1u : 0u) | (uint32_t(mat.alphaMode) << 1) | (mat.unlit ? 8u : 0u);
  // Beer-Lambert's coefficient per unit length: white light keeps attenuationColor after
  // attenuationDistance. A channel of colour 0 absorbs all but a trace (1e-6) over that distance.
  Vec3 attenuation{0, 0, 0};
  if (mat.attenuationDistance > 0 && std::isfinite(mat.attenuationDistance))
    for (int k = 0; k < 3; ++k)
      (&attenuation.x)[k] = -std::log(std::clamp((&mat.attenuationColor.x)[k], 1e-6f, 1.0f)) / mat.attenuationDistance;
  const auto f = [&](float x) { words.push_back(floatBits(x)); };
  const auto f3 = [&](Vec3 v) { f(v.x), f(v.y), f(v.z); };
  f(mat.baseColorFactor.x), f(mat.baseColorFactor.y), f(mat.baseColorFactor.z), f(mat.baseColorFactor.w);
  f3(mat.emissive);
  words.push_back(flags);
  f(mat.alphaCutoff), f(mat.metallic), f(mat.roughness), f(mat.normalScale);
  f(mat.ior), f(mat.specular), f3(mat.specularColor);                                    // 12
  f(mat.transmission), f(mat.thickness), f3(attenuation), f(mat.dispersion);            // 17
  f(mat.diffuseTransmission), f3(mat.diffuseTransmissionColor);                         // 23
  f(mat.clearcoat), f(mat.clearcoatRoughness), f(mat.clearcoatNormalScale);             // 27
  f3(mat.sheenColor), f(mat.sheenRoughness);                                            // 30
  f(mat.iridescence), f(mat.iridescenceIor), f(mat.iridescenceThicknessMin), f(mat.iridescenceThicknessMax);  // 34
  f(mat.anisotropyStrength), f(mat.anisotropyRotation);                                 // 38
  words.resize(first + kMaterialFactorWords, 0u);
  for (const TextureRef* t : mat.textureSlots()) {
    words.push_back(uint32_t(t->index));
    for (float x : t->transform.matrix()) f(x);
    words.push_back(0u);
  }
  assert(words.size() - first == kMaterialRecordWords);
}

}  // namespace

SceneSections layoutSceneSections(const Scene& scene) {
  SceneSections out;
  const auto next = [&](uint64_t& total, size_t count, const char* what) {
    const uint64_t first = total;
    total += count;
    if (total * 4 >= (uint64_t{1} << 32))
      throw Error("scene \"" + scene.name + "\": its meshes' " + what + " come to " + std::to_string(total) +
                  ", over the 2^30 that rtwave's 32-bit word offsets address");
    return uint32_t(first);
  };
  for (const Mesh& mesh : scene.meshes) {
    MeshSections m;
    const size_t vertices = mesh.positions.size();
    m.attributes = (mesh.colors.size() == vertices && vertices ? kMeshHasColors : 0u) |
                   (mesh.tangents.size() == vertices && vertices ? kMeshHasTangents : 0u) |
                   (mesh.normals.size() == vertices && vertices ? kMeshHasNormals : 0u) |
                   (mesh.uvs.size() == vertices && vertices ? kMeshHasUvs : 0u);
    m.firstIndexWord = next(out.indexWords, mesh.indices.size(), "index words");
    m.firstVertex = next(out.vertices, vertices, "vertices");
    m.firstNormal = m.attributes & kMeshHasNormals ? next(out.normals, vertices, "normals") : 0;
    m.firstUv = m.attributes & kMeshHasUvs ? next(out.uvs, vertices, "UVs") : 0;
    m.firstColor = m.attributes & kMeshHasColors ? next(out.colors, vertices, "colours") : 0;
    m.firstTangent = m.attributes & kMeshHasTangents ? next(out.tangents, vertices, "tangents") : 0;
    m.firstTriangle = next(out.triangles, mesh.triangleCount(), "triangles");
    m.triangleCount = uint32_t(mesh.triangleCount());
    m.vertexCount = uint32_t(vertices);
    out.meshes.push_back(m);
  }
  return out;
}

namespace {

// Scene data words; textures are shrunk (largest first, one mip level at a time) to fit `limit`.
std::vector<uint32_t> packSceneData(const Scene& scene, GpuSceneInfo& info, uint64_t limit,
                                    std::vector<std::string>& notes) {
  std::vector<uint32_t> words;
  auto at = [&] { return uint32_t(words.size()); };
  const SceneSections sections = layoutSceneSections(scene);
  info.meshWord = at();
  for (const MeshSections& m : sections.meshes) {
    words.insert(words.end(), {m.firstIndexWord, m.firstVertex, m.firstNormal, m.firstUv, m.firstTriangle, m.triangleCount,
                               m.vertexCount, m.attributes, m.firstColor, m.firstTangent, 0u, 0u});
  }
  static_assert(kMeshRecordWords == 12);
  // Each section holds the meshes in order, each mesh only the attributes it has.
  const auto section = [&](uint32_t& word, uint64_t elements, uint32_t wordsPerElement, auto&& fill) {
    word = at();
    const size_t first = words.size();
    words.resize(first + elements * wordsPerElement);
    for (size_t m = 0; m < scene.meshes.size(); ++m) fill(scene.meshes[m], sections.meshes[m], &words[first]);
  };
  const auto put = [](uint32_t* out, std::initializer_list<float> values) {
    for (float v : values) *out++ = floatBits(v);
  };
  section(info.indexWord, sections.indexWords, 1, [](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
    std::copy(mesh.indices.begin(), mesh.indices.end(), out + m.firstIndexWord);
  });
  section(info.positionWord, sections.vertices, kPositionWords, [&](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      put(out + kPositionWords * (m.firstVertex + v), {mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z});
  });
  section(info.normalWord, sections.normals, kNormalWords, [&](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
    if (!(m.attributes & kMeshHasNormals)) return;
    for (size_t v = 0; v < mesh.normals.size(); ++v)
      put(out + kNormalWords * (m.firstNormal + v), {mesh.normals[v].x, mesh.normals[v].y, mesh.normals[v].z});
  });
  section(info.uvWord, sections.uvs, kUvWords, [&](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
    if (!(m.attributes & kMeshHasUvs)) return;
    for (size_t v = 0; v < mesh.uvs.size(); ++v) put(out + kUvWords * (m.firstUv + v), {mesh.uvs[v].x, mesh.uvs[v].y});
  });
  section(info.colorWord, sections.colors, kColorWords, [&](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
    if (!(m.attributes & kMeshHasColors)) return;
    for (size_t v = 0; v < mesh.colors.size(); ++v) {
      const Vec4 c = mesh.colors[v];
      put(out + kColorWords * (m.firstColor + v), {c.x, c.y, c.z, c.w});
    }
  });
  section(info.tangentWord, sections.tangents, kTangentWords, [&](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
    if (!(m.attributes & kMeshHasTangents)) return;
    for (size_t v = 0; v < mesh.tangents.size(); ++v) {
      const Vec4 t = mesh.tangents[v];
      put(out + kTangentWords * (m.firstTangent + v), {t.x, t.y, t.z, t.w});
    }
  });
  section(info.triangleMaterialWord, sections.triangles, kTriangleMaterialWords,
          [](const Mesh& mesh, const MeshSections& m, uint32_t* out) {
            for (size_t t = 0; t < mesh.triangleCount(); ++t)
              out[m.firstTriangle + t] = t < mesh.triangleMaterial.size() ? mesh.triangleMaterial[t] : 0;
          });

  info.materialWord = at();
  info.materialCount = uint32_t(scene.materials.size());
  for (const Material& mat : scene.materials) packMaterial(mat, words);
  info.albedoTableWord = at();
  for (float f : albedo::tables()) words.push_back(floatBits(f));
  info.punctualWord = at();
  info.punctualCount = uint32_t(scene.lights.size());
  for (const PunctualLight& l : scene.lights) {
    words.insert(words.end(), {uint32_t(l.type), floatBits(l.position.x), floatBits(l.position.y), floatBits(l.position.z),
                               floatBits(l.direction.x), floatBits(l.direction.y), floatBits(l.direction.z),
                               floatBits(l.intensity.x), floatBits(l.intensity.y), floatBits(l.intensity.z), floatBits(l.range),
                               floatBits(std::cos(l.innerConeAngle)), floatBits(std::cos(l.outerConeAngle)), 0u, 0u, 0u});
  }
  static_assert(kPunctualLightWords == 16);
  // The light tree may take up to an eighth of the binding.
  const double emissive = packEmissiveTriangles(scene, info, words, limit / 8, notes);
  packLightSelection(lightPowers(scene, emissive), info, words);
  // At most half of a binding for the environment: geometry and textures need the rest.
  packEnvironment(scene.environment, info, words, limit / 2, notes);

  // Textures: drop top mip levels of the largest texture until everything fits the binding.
  std::vector<std::vector<Texture::Level>> levels;
  uint64_t texels = 0;
  for (const Texture& tex : scene.textures) {
    std::vector<Texture::Level> mips(tex.mips.begin(), tex.mips.begin() + std::min<size_t>(tex.mips.size(), kMaxTextureMips));
    for (const auto& l : mips) texels += uint64_t(l.width) * l.height;
    levels.push_back(std::move(mips));
  }
  const uint64_t fixedBytes = (uint64_t(words.size()) + scene.textures.size() * kTextureRecordWords) * 4;
  std::vector<bool> shrunk(levels.size(), false);
  size_t droppedLevels = 0;
  while (fixedBytes + texels * 4 > limit) {
    auto largest = std::max_element(levels.begin(), levels.end(), [](const auto& a, const auto& b) {
      return a.empty() || (!b.empty() && uint64_t(a[0].width) * a[0].height < uint64_t(b[0].width) * b[0].height);
    });
    if (largest == levels.end() || largest->size() <= 1)
      throw Error("the scene's geometry and materials need " + std::to_string(fixedBytes) +
                  " bytes of scene data, over the device's maxStorageBufferBindingSize of " + std::to_string(limit));
    texels -= uint64_t((*largest)[0].width) * (*largest)[0].height;
    shrunk[size_t(largest - levels.begin())] = true;
    ++droppedLevels;
    largest->erase(largest->begin());
  }
  if (droppedLevels > 0)
    notes.push_back("textures: dropped the " + std::to_string(droppedLevels) + " largest mip levels (of " +
                    std::to_string(std::count(shrunk.begin(), shrunk.end(), true)) + " textures) to fit the device's " +
                    "maxStorageBufferBindingSize of " + std::to_string(limit) + " bytes");
  info.textureWord = at();
  info.textureCount = uint32_t(scene.textures.size());
  words.resize(words.size() + scene.textures.size() * kTextureRecordWords);
  info.texelWord = at();
  for (size_t t = 0; t < levels.size(); ++t) {
    uint32_t* rec = &words[info.textureWord + t * kTextureRecordWords];
    rec[0] = levels[t].empty() ? 0 : levels[t][0].width;
    rec[1] = levels[t].empty() ? 0 : levels[t][0].height;
    rec[2] = uint32_t(levels[t].size());
    rec[3] = scene.textures[t].srgb ? 1 : 0;
    for (size_t m = 0; m < levels[t].size(); ++m) {
      words[info.textureWord + t * kTextureRecordWords + 4 + m] = at() - info.texelWord;
      const auto& rgba = levels[t][m].rgba;
      const size_t start = words.size();
      words.resize(start + rgba.size() / 4);
      std::memcpy(&words[start], rgba.data(), rgba.size());
    }
  }
  if (words.empty()) words.push_back(0);
  return words;
}

}  // namespace

gpu::BindGroupLayoutHandle GpuScene::createLayout(const gpu::Device& device) {
  const gpu::BufferSlot slots[] = {{0, WGPUBufferBindingType_Uniform},
                                   {1, WGPUBufferBindingType_ReadOnlyStorage},
                                   {2, WGPUBufferBindingType_ReadOnlyStorage},
                                   {3, WGPUBufferBindingType_ReadOnlyStorage}};
  static_assert(std::size(slots) - 1 == kStorageBindings, "kStorageBindings counts the storage slots");
  return gpu::createBindGroupLayout(device, slots, "rtwave scene (group 1)");
}

GpuScene::GpuScene(const gpu::Device& device, const Scene& scene, const SceneAccel& accel) : device_(&device) {
  using namespace gpu;
  const TlasBuild& tlas = accel.tlas;
  const uint32_t n = tlas.instanceCount, padded = tlas.paddedCount;
  meshCount_ = uint32_t(scene.meshes.size());
  info_.instanceCount = n;
  info_.tlasPaddedCount = padded;
  info_.tlasDepth = tlas.depth;
  tlasNodeCount_ = uint32_t(tlas.nodes.size());
  info_.tlasWideRow = tlasNodeCount_ * kNodeRows;
  info_.instanceRow = 2 * tlasNodeCount_ * kNodeRows;
  const Vec3 sun = normalize(scene.sun.direction);
  const float sunDir[3] = {sun.x, sun.y, sun.z};
  std::memcpy(info_.sunDirection, sunDir, 12);
  std::memcpy(info_.sunColor, &scene.sun.color, 12);
  info_.sunEnabled = scene.sun.enabled && isFinite(sun) ? 1 : 0;
  info_.sunCosHalfAngle = float(std::cos(std::clamp(double(scene.sun.angularDiameterDegrees), 0.0, 180.0) * 0.5 *
                                         3.14159265358979 / 180.0));

  // accel rows: TLAS nodes are written by the build; the rest is uploaded now. A scene that moves
  // also keeps every instance's open-key transform for motion blur (setMotion).
  const bool moves = scene.animation.moves();
  info_.motionInstanceRow = moves ? info_.instanceRow + n * kInstanceRows : kNoMotion;
  info_.motionPositionWord = kNoMotion;
  const uint64_t accelRows = uint64_t(info_.instanceRow) + uint64_t(n) * kInstanceRows + (moves ? uint64_t(n) * 3 : 0);
  const uint64_t blasBytes = accel.blasRecords.size() * sizeof(BlasRecord);
  checkBinding(device, accelRows * 16, "TLAS nodes and instance records");
  checkBinding(device, blasBytes, "BLAS nodes and triangles");
  const WGPUBufferUsage storage = WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst | WGPUBufferUsage_CopySrc;
  accel_ = Buffer::create(device, accelRows * 16, storage, "rtwave accel");
  blas_ = Buffer::create(device, blasBytes, storage, "rtwave blas");
  fillWords(device, accel_, 0xDEADBEEFu);  // TLAS rows stay poisoned until the first build
  upload(device, accel_, std::as_bytes(std::span(accel.instances)), uint64_t(info_.instanceRow) * 16);
  upload(device, blas_, std::as_bytes(std::span(accel.blasRecords)));

  std::vector<uint32_t> data = packSceneData(scene, info_, device.limits().maxStorageBufferBindingSize, notes_);
  if (!scene.animation.deformations.empty()) {
    // Deforming vertices' open key for motion blur: a copy of the positions (setMotion writes it).
    info_.motionPositionWord = uint32_t(data.size());
    const size_t words = 3 * size_t(std::accumulate(scene.meshes.begin(), scene.meshes.end(), size_t{0},
                                                    [](size_t a, const Mesh& m) { return a + m.positions.size(); }));
    data.insert(data.end(), data.begin() + info_.positionWord, data.begin() + info_.positionWord + words);
    checkBinding(device, data.size() * 4, "scene data with the deforming meshes' open-key vertices");
  }
  sceneData_ = Buffer::create(device, data.size() * 4, storage, "rtwave scene data");
  uploadArray<uint32_t>(device, sceneData_, data);
  infoBuffer_ = Buffer::create(device, sizeof(GpuSceneInfo), WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst,
                               "rtwave scene info");
  upload(device, infoBuffer_, std::as_bytes(std::span(&info_, 1)));

  layout_ = createLayout(device);
  const BufferBinding bindings[] = {{0, infoBuffer_.get()}, {1, accel_.get()}, {2, blas_.get()}, {3, sceneData_.get()}};
  group_ = createBindGroup(device, layout_.get(), bindings, "rtwave scene (group 1)");

  // The TLAS build: work buffer (keys, values, instance bounds, mesh bounds, PLOC clusters and
  // neighbours) and its passes. Everything the build writes starts poisoned, so a build that did not
  // run cannot pass a check.
  constexpr uint32_t kPoison = 0xDEADBEEFu;
  std::vector<uint32_t> work(2 * size_t(padded) + 8 * size_t(n), kPoison);
  for (size_t m = 0; m < scene.meshes.size(); ++m) appendBox(work, accel.blas[m].bounds);
  const uint32_t clusterWord = uint32_t(work.size());
  if (tlas.builder == TlasBuilder::Ploc) work.resize(work.size() + 17 * size_t(n) + 8 + 2 * gpu::groupsFor(n, kPlocChunk), kPoison);
  checkBinding(device, work.size() * 4, "TLAS build work");
  work_ = Buffer::create(device, work.size() * 4, storage, "tlas work");
  uploadArray<uint32_t>(device, work_, work);
  centroidBounds_ = Buffer::create(device, 32, WGPUBufferUsage_Storage, "tlas centroid bounds");

  meshRoots_ = accel.meshRoot;
  firstVertex_.assign(1, 0);
  for (const Mesh& mesh : scene.meshes) firstVertex_.push_back(firstVertex_.back() + uint32_t(mesh.positions.size()));
  for (uint32_t m = 0; m < meshCount_; ++m) meshAlphaTested_.push_back(accel.alpha.meshTested(m));
  std::vector<BuildPassParams> params;
  uint32_t log2n = 0;
  while ((1ull << log2n) < n) ++log2n;
  const BuildPassParams base{n, padded, 0, 0, 0, clusterWord, info_.instanceRow, kMaxTlasDepth - log2n, 0, tlasNodeCount_,
                             info_.tlasWideRow, info_.motionInstanceRow};
  paramStride_ = std::max<uint32_t>(sizeof(BuildPassParams), device.limits().minUniformBufferOffsetAlignment);

  buildModule_ = createShaderModule(device, std::string(wgsl::wide_grid) + std::string(wgsl::tlas_build), "tlas_build.wgsl");
  const BufferSlot buildSlots[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(BuildPassParams)},
                                   {1, WGPUBufferBindingType_Storage},
                                   {2, WGPUBufferBindingType_Storage},
                                   {3, WGPUBufferBindingType_Storage}};
  buildLayout_ = createBindGroupLayout(device, buildSlots, "tlas build");
  const WGPUBindGroupLayout layouts[] = {buildLayout_.get()};
  for (auto [pipeline, entry] : {std::pair{&reset_, "tlasReset"}, {&bounds_, "tlasBounds"}, {&morton_, "tlasMorton"},
                                 {&sort_, "tlasSort"}, {&sortLocal_, "tlasSortLocal"}, {&refit_, "tlasRefit"},
                                 {&ploc_, "tlasPloc"}, {&plocInit_, "tlasPlocInit"}, {&plocNearest_, "tlasPlocNearest"},
                                 {&plocCount_, "tlasPlocCount"}, {&plocScan_, "tlasPlocScan"}, {&plocWrite_, "tlasPlocWrite"},
                                 {&widen_, "tlasWiden"}})
    *pipeline = createComputePipeline(device, buildModule_.get(), entry, layouts, entry);

  steps_.push_back({reset_.get(), 1, 1, 0});
  params.push_back(base);
  steps_.push_back({bounds_.get(), n, kGroupSize, 0});
  steps_.push_back({morton_.get(), padded, kGroupSize, 0});
  // Bitonic sort: every pass whose pairs lie within a block of kSortBlock keys runs in workgroup memory
  // (one dispatch sorts all blocks; one finishes each larger merge), the rest one dispatch per pass.
  const uint32_t blocks = (padded + kSortBlock - 1) / kSortBlock;
  steps_.push_back({sortLocal_.get(), blocks * kSortGroup, kSortGroup, 0});
  for (uint32_t k = kSortBlock * 2; k <= padded; k <<= 1) {
    for (uint32_t j = k >> 1; j >= kSortBlock; j >>= 1) {
      BuildPassParams p = base;
      p.k = k;
      p.j = j;
      steps_.push_back({sort_.get(), padded / 2, kGroupSize, uint32_t(params.size())});
      params.push_back(p);
    }
    BuildPassParams p = base;
    p.k = k;
    steps_.push_back({sortLocal_.get(), blocks * kSortGroup, kSortGroup, uint32_t(params.size())});
    params.push_back(p);
  }
  if (tlas.builder == TlasBuilder::Ploc) {
    steps_.push_back({plocInit_.get(), n, kGroupSize, 0});
    // One workgroup per block of kPlocChunk clusters (at most 512: the kernels read the block from
    // workgroup_id.x alone, which holds it below the 65535 groups of one dimension).
    const uint32_t spread = plocSpreadRounds(n), plocBlocks = gpu::groupsFor(n, kPlocChunk);
    for (uint32_t slot = 0; slot < 2; ++slot) {
      BuildPassParams p = base;
      p.plocSlot = slot;
      params.push_back(p);
    }
    const uint32_t slotEntry[2] = {uint32_t(params.size()) - 2, uint32_t(params.size()) - 1};
    for (uint32_t r = 0; r < spread; ++r) {
      const uint32_t entry = slotEntry[r % 2];
      steps_.push_back({plocNearest_.get(), n, kGroupSize, entry});
      steps_.push_back({plocCount_.get(), plocBlocks * kPlocGroup, kPlocGroup, entry});
      steps_.push_back({plocScan_.get(), 1, 1, entry});
      steps_.push_back({plocWrite_.get(), plocBlocks * kPlocGroup, kPlocGroup, entry});
    }
    steps_.push_back({ploc_.get(), kPlocGroup, kPlocGroup, slotEntry[spread % 2]});  // one workgroup
  } else {
    for (int level = std::max(int(tlas.depth) - 1, 0); level >= 0; --level) {  // one level for a single instance
      BuildPassParams p = base;
      p.level = uint32_t(level);
      steps_.push_back({refit_.get(), 1u << level, kGroupSize, uint32_t(params.size())});
      params.push_back(p);
    }
  }
  steps_.push_back({widen_.get(), tlasNodeCount_, kGroupSize, 0});

  std::vector<std::byte> ring(params.size() * paramStride_);
  for (size_t i = 0; i < params.size(); ++i) std::memcpy(ring.data() + i * paramStride_, &params[i], sizeof(BuildPassParams));
  buildParams_ = Buffer::create(device, ring.size(), WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "tlas build params");
  upload(device, buildParams_, ring);
  const BufferBinding buildBindings[] = {{0, buildParams_.get(), 0, sizeof(BuildPassParams)},
                                         {1, accel_.get()},
                                         {2, work_.get()},
                                         {3, centroidBounds_.get()}};
  buildGroup_ = createBindGroup(device, buildLayout_.get(), buildBindings, "tlas build");
  if (!scene.animation.deformations.empty())
    deformer_ = std::make_unique<GpuDeformer>(device, scene, accel, info_, sceneData_, blas_, work_, 2 * padded + 8 * n);
}

GpuScene::~GpuScene() = default;

namespace {

// The scene's instances at `pose`: those placed by a node take its world transform.
std::vector<Instance> instancesAt(const Scene& scene, const ScenePose& pose) {
  const std::vector<uint32_t>& nodes = scene.animation.instanceNode;
  std::vector<Instance> instances = scene.instances;
  for (size_t i = 0; i < instances.size() && i < nodes.size(); ++i)
    if (nodes[i] != kNoNode && nodes[i] < pose.world.size()) placeAtPose(instances[i], pose.world[nodes[i]]);
  return instances;
}

}  // namespace

void GpuScene::setShutter(double openTime, double closeTime) {
  if (info_.shutterOpen == float(openTime) && info_.shutterClose == float(closeTime)) return;
  info_.shutterOpen = float(openTime);
  info_.shutterClose = float(closeTime);
  gpu::upload(*device_, infoBuffer_, std::as_bytes(std::span(&info_, 1)));
}

void GpuScene::setPose(const Scene& scene, const ScenePose& pose) {
  // Instances change where a node places them, or where the last pose blurred them (their motion
  // bits go); the atrium's, placed by no node, are not uploaded again.
  const std::vector<uint32_t>& nodes = scene.animation.instanceNode;
  if (blurred_ || std::any_of(nodes.begin(), nodes.end(), [](uint32_t node) { return node != kNoNode; }))
    setInstances(instancesAt(scene, pose));
  blurred_ = false;
  if (deformer_) deformer_->setPose(pose, nullptr);
  setShutter(pose.time, pose.time);
}

void GpuScene::setMotion(const Scene& scene, const ScenePose& open, const ScenePose& close, double openTime, double closeTime) {
  if (!(closeTime > openTime)) {
    setPose(scene, close);
    return;
  }
  const std::vector<Instance> opened = instancesAt(scene, open), closed = instancesAt(scene, close);
  std::vector<InstanceRecord> records(closed.size());
  std::vector<float> openRows;
  for (size_t i = 0; i < closed.size(); ++i) {
    records[i] = makeInstanceRecord(closed[i], meshRoots_[closed[i].mesh], meshAlphaTested_[closed[i].mesh]);
    const bool moving = info_.motionInstanceRow != kNoMotion && std::memcmp(&opened[i].objectToWorld, &closed[i].objectToWorld, sizeof(Mat3x4)) != 0;
    if (moving) records[i].mask |= kInstanceMoving;
    if (deformer_ && deformer_->deforms(closed[i].mesh)) records[i].mask |= kInstanceDeforming;
    // Hidden at either end (a node scaled to nothing): hidden over the shutter.
    if (opened[i].mask == 0) records[i].mask &= ~0xFFu;
    for (const auto& row : opened[i].objectToWorld.m) openRows.insert(openRows.end(), row, row + 4);
  }
  gpu::upload(*device_, accel_, std::as_bytes(std::span(records)), uint64_t(info_.instanceRow) * 16);
  if (info_.motionInstanceRow != kNoMotion)
    gpu::uploadArray<float>(*device_, accel_, openRows, uint64_t(info_.motionInstanceRow) * 16);
  if (deformer_) deformer_->setPose(close, &open);
  blurred_ = true;
  setShutter(openTime, closeTime);
}

void GpuScene::recordDeformation(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* deformTimestamps,
                                 const WGPUPassTimestampWrites* refitTimestamps) const {
  if (!deformer_) return;
  deformer_->recordDeform(encoder, deformTimestamps);
  deformer_->recordRefit(encoder, refitTimestamps);
}

void GpuScene::setInstances(const std::vector<Instance>& instances) {
  if (instances.size() != info_.instanceCount)
    throw Error("setInstances: " + std::to_string(instances.size()) + " instances given, the scene has " +
                std::to_string(info_.instanceCount));
  std::vector<InstanceRecord> records(instances.size());
  for (size_t i = 0; i < instances.size(); ++i) {
    if (instances[i].mesh >= meshCount_ || meshRoots_[instances[i].mesh] == kEmptyChild)
      throw Error("setInstances: instance " + std::to_string(i) + " uses a mesh without a BLAS");
    records[i] = makeInstanceRecord(instances[i], meshRoots_[instances[i].mesh], meshAlphaTested_[instances[i].mesh]);
  }
  gpu::upload(*device_, accel_, std::as_bytes(std::span(records)), uint64_t(info_.instanceRow) * 16);
}

void GpuScene::recordTlasBuild(WGPUCommandEncoder encoder, const WGPUPassTimestampWrites* timestamps) const {
  gpu::ComputePass pass(encoder, "TLAS build", timestamps);
  const uint32_t maxX = device_->limits().maxComputeWorkgroupsPerDimension;
  for (const Step& step : steps_) {
    const uint32_t groups = std::max(1u, gpu::groupsFor(step.threads, step.groupSize));
    const uint32_t gx = std::min(groups, maxX), gy = gpu::groupsFor(groups, gx);
    pass.pipeline(step.pipeline).bindGroup(0, buildGroup_.get(), {step.ringIndex * paramStride_}).dispatch(gx, gy);
  }
}

std::vector<Vec3> GpuScene::readPositions(uint32_t mesh) const {
  if (mesh + 1 >= firstVertex_.size()) throw Error("readPositions: no mesh " + std::to_string(mesh));
  const uint32_t count = firstVertex_[mesh + 1] - firstVertex_[mesh];
  return gpu::readArray<Vec3>(*device_, sceneData_, count, (uint64_t(info_.positionWord) + 3ull * firstVertex_[mesh]) * 4);
}

std::vector<BlasRecord> GpuScene::readBlasRecords() const {
  return gpu::readArray<BlasRecord>(*device_, blas_, size_t(blas_.size() / sizeof(BlasRecord)));
}

GpuTlas GpuScene::readTlas() const {
  using namespace gpu;
  GpuTlas out;
  const uint32_t n = info_.instanceCount, padded = info_.tlasPaddedCount;
  const std::vector<uint32_t> work = readArray<uint32_t>(*device_, work_, 2 * size_t(padded) + 8 * size_t(n));
  out.sortedCodes.assign(work.begin(), work.begin() + padded);
  out.sortedInstances.assign(work.begin() + padded, work.begin() + 2 * padded);
  for (uint32_t i = 0; i < n; ++i) {
    Aabb box;
    const uint32_t* w = &work[2 * size_t(padded) + 8 * size_t(i)];
    float lo[3], hi[3];
    std::memcpy(lo, w, 12);
    std::memcpy(hi, w + 4, 12);
    if (!(lo[0] > hi[0])) box = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    out.worldBounds.push_back(box);
  }
  const auto rows = readArray<uint32_t>(*device_, accel_, size_t(info_.instanceRow) * 4);
  out.nodes.resize(tlasNodeCount_);
  std::memcpy(out.nodes.data(), rows.data(), out.nodes.size() * sizeof(BvhNode));
  out.wideNodes.resize(tlasNodeCount_);
  std::memcpy(out.wideNodes.data(), rows.data() + size_t(info_.tlasWideRow) * 4, out.wideNodes.size() * sizeof(BvhWideNode));
  return out;
}

}  // namespace rtwave
