#include "rtwave/trace/scene_footprint.h"

#include <algorithm>
#include <cstdio>

#include "materials/albedo_tables.h"
#include "rtwave/accel/scene_accel.h"
#include "rtwave/error.h"
#include "rtwave/trace/gpu_scene.h"

namespace rtwave {

namespace {

constexpr uint64_t kRecordBytes = sizeof(BlasRecord);
constexpr uint64_t kLeafTriangles = 4;  // BlasBuildSettings::maxLeafSize: a node with more is always split
constexpr double kExpectedRecordsPerTriangle = 1.27;  // SceneFootprint::blasExpectedBytes

// The fewest wide nodes a BLAS over `triangles` can have: its leaves hold at most kLeafTriangles each,
// and a node has at most kBlasWidth children.
uint64_t leastBlasNodes(uint64_t triangles) {
  const uint64_t leaves = (triangles + kLeafTriangles - 1) / kLeafTriangles;
  return std::max<uint64_t>(1, (leaves + kBlasWidth - 3) / (kBlasWidth - 1));
}

std::string thousands(uint64_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

// Sizes in MiB, as the limits are given; small ones in KiB or bytes.
std::string mebibytes(uint64_t bytes) {
  char text[32];
  if (bytes >= (uint64_t{1} << 20)) std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / double(1 << 20));
  else if (bytes >= 1024) std::snprintf(text, sizeof text, "%.1f KiB", double(bytes) / 1024.0);
  else std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
  return text;
}

std::string bytesAndMib(uint64_t bytes) { return thousands(bytes) + " bytes (" + mebibytes(bytes) + ")"; }

}  // namespace

uint64_t SceneFootprint::geometryBytes() const {
  return meshRecordBytes + indexBytes + positionBytes + normalBytes + uvBytes + colorBytes + tangentBytes + triangleMaterialBytes +
         motionPositionBytes;
}

uint64_t SceneFootprint::sceneDataBytes() const {
  return geometryBytes() + materialBytes + emissiveBytes + environmentBytes + textureBytes;
}

uint64_t SceneFootprint::sceneDataLeastBytes() const {
  return geometryBytes() + materialBytes + emissiveLeastBytes + environmentLeastBytes + textureLeastBytes;
}

WGPULimits webgpuDefaultLimits() {
  WGPULimits limits{};
  limits.maxStorageBufferBindingSize = uint64_t{128} << 20;
  limits.maxBufferSize = uint64_t{256} << 20;
  limits.maxStorageBuffersPerShaderStage = 8;
  return limits;
}

SceneFootprint measureSceneFootprint(const Scene& scene) {
  SceneFootprint f;
  std::vector<bool> used(scene.meshes.size(), false);
  for (const Instance& i : scene.instances)
    if (i.mesh < used.size()) used[i.mesh] = true;
  uint64_t blasRecords = 0;
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    if (!used[m]) continue;
    const uint64_t triangles = scene.meshes[m].triangleCount();
    f.uniqueTriangles += triangles;
    f.uniqueVertices += scene.meshes[m].positions.size();
    blasRecords += triangles + leastBlasNodes(triangles);
  }
  f.blasLeastBytes = blasRecords * kRecordBytes;
  f.blasExpectedBytes = std::max(f.blasLeastBytes, uint64_t(double(f.uniqueTriangles) * kExpectedRecordsPerTriangle) * kRecordBytes);

  const uint64_t n = scene.instances.size();
  f.instances = n;
  uint64_t padded = 1;
  while (padded < n) padded *= 2;
  const bool moves = scene.animation.moves();
  f.accelBytes = (2 * std::max<uint64_t>(1, padded - 1) * 4 + n * (7 + (moves ? 3 : 0))) * 16;

  const SceneSections sections = layoutSceneSections(scene);
  f.meshRecordBytes = uint64_t(kMeshRecordWords) * 4 * scene.meshes.size();
  f.indexBytes = sections.indexWords * 4;
  f.positionBytes = sections.vertices * kPositionWords * 4;
  f.normalBytes = sections.normals * kNormalWords * 4;
  f.uvBytes = sections.uvs * kUvWords * 4;
  f.colorBytes = sections.colors * kColorWords * 4;
  f.tangentBytes = sections.tangents * kTangentWords * 4;
  f.triangleMaterialBytes = sections.triangles * kTriangleMaterialWords * 4;
  if (!scene.animation.deformations.empty()) f.motionPositionBytes = f.positionBytes;

  // Light choice: 5 words of kinds, then the punctual lights' CDF (packLightSelection).
  f.materialBytes = (uint64_t(scene.materials.size()) * kMaterialRecordWords + albedo::tables().size() +
                     uint64_t(scene.lights.size()) * kPunctualLightWords + 5 + scene.lights.size() + 1) * 4;
  std::vector<uint64_t> meshEmitters(scene.meshes.size(), 0);
  for (size_t k = 0; k < scene.meshes.size(); ++k) {
    const Mesh& mesh = scene.meshes[k];
    for (size_t t = 0; used[k] && t < mesh.triangleCount(); ++t) {
      const uint32_t m = t < mesh.triangleMaterial.size() ? mesh.triangleMaterial[t] : 0;
      meshEmitters[k] += m < scene.materials.size() && scene.materials[m].emits();
    }
  }
  uint64_t emitters = 0;
  for (const Instance& inst : scene.instances)
    if (inst.mesh < meshEmitters.size()) emitters += meshEmitters[inst.mesh];
  // (instance, primitive) pairs and the power CDF; the tree's nodes (a leaf per emitter) and trails
  // (packEmissiveTriangles).
  f.emissiveLeastBytes = (2 * emitters + emitters + 1) * 4;
  f.emissiveBytes = f.emissiveLeastBytes + (emitters ? ((2 * emitters - 1) * kLightTreeNodeWords + emitters) * 4 : 0);

  const EnvironmentMap& map = scene.environment.map;
  if (!map.empty()) {
    f.environmentBytes = environmentMapBytes(map.width, map.height);
    uint64_t w = map.width, h = map.height;
    while (w > 1 && h > 1) w /= 2, h /= 2;
    f.environmentLeastBytes = environmentMapBytes(w, h);
  }
  for (const Texture& tex : scene.textures) {
    const size_t levels = std::min<size_t>(tex.mips.size(), kMaxTextureMips);
    f.textureBytes += kTextureRecordWords * 4;
    f.textureLeastBytes += kTextureRecordWords * 4;
    for (size_t l = 0; l < levels; ++l) f.textureBytes += uint64_t(tex.mips[l].width) * tex.mips[l].height * 4;
    if (levels > 0) f.textureLeastBytes += uint64_t(tex.mips[levels - 1].width) * tex.mips[levels - 1].height * 4;
  }
  return f;
}

void requireSceneFits(const Scene& scene, const SceneFootprint& f, const WGPULimits& limits, const std::string& adapterName) {
  const uint64_t limit = std::min(limits.maxStorageBufferBindingSize, limits.maxBufferSize);
  const std::string limitName = limits.maxStorageBufferBindingSize <= limits.maxBufferSize ? "maxStorageBufferBindingSize"
                                                                                              : "maxBufferSize";
  const std::string over = ", over the device's " + limitName + " of " + bytesAndMib(limit) + " (adapter " + adapterName + ")";
  const std::string head = "scene \"" + scene.name + "\" does not fit this device, refused before building its BVHs: ";
  const std::string larger = "or use an adapter that offers " + limitName + " of at least ";
  if (f.blasLeastBytes > limit || f.blasLeastBytes / kRecordBytes > kMaxBlasRecords) {
    // What typically fits: a triangle takes 1.27 records.
    const uint64_t fitting =
        uint64_t(double(std::min<uint64_t>(limit, kMaxBlasRecords * kRecordBytes)) / (kExpectedRecordsPerTriangle * kRecordBytes));
    throw Error(head + "its BLAS records need at least " + bytesAndMib(f.blasLeastBytes) + " for " + thousands(f.uniqueTriangles) +
                " unique triangles (" + std::to_string(kRecordBytes) + " bytes each, and their nodes)" + over +
                ". It would fit with at most about " + thousands(fitting) +
                " unique triangles (simplify the meshes; instances of one mesh add nothing here), " + larger +
                bytesAndMib(f.blasLeastBytes));
  }
  if (f.accelBytes > limit)
    throw Error(head + "its TLAS nodes and instance records need " + bytesAndMib(f.accelBytes) + " for " +
                thousands(f.instances) + " instances" + over + ". It would fit with fewer instances, " + larger +
                bytesAndMib(f.accelBytes));
  if (f.sceneDataLeastBytes() > limit) {
    const std::pair<const char*, uint64_t> parts[] = {
        {"indices", f.indexBytes},          {"positions", f.positionBytes + f.motionPositionBytes},
        {"normals", f.normalBytes},         {"UVs", f.uvBytes},
        {"vertex colours", f.colorBytes},   {"tangents", f.tangentBytes},
        {"triangle materials", f.triangleMaterialBytes}, {"materials and lights", f.materialBytes + f.emissiveLeastBytes},
        {"textures at their last mip level", f.textureLeastBytes}, {"the environment map, halved", f.environmentLeastBytes}};
    std::string list;
    for (const auto& [name, bytes] : parts)
      if (bytes > 0) list += (list.empty() ? "" : ", ") + std::string(name) + " " + mebibytes(bytes);
    throw Error(head + "its scene data need at least " + bytesAndMib(f.sceneDataLeastBytes()) + " (" + list + ")" + over +
                ". It would fit with fewer unique vertices and triangles (" + thousands(f.uniqueVertices) + " vertices and " +
                thousands(f.uniqueTriangles) + " triangles now), or without the vertex attributes no material reads, " + larger +
                bytesAndMib(f.sceneDataLeastBytes()));
  }
}

std::vector<std::string> describeSceneFootprint(const SceneFootprint& f, const WGPULimits& limits, const std::string& limitsName) {
  const uint64_t limit = std::min(limits.maxStorageBufferBindingSize, limits.maxBufferSize);
  const auto share = [&](uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f%%", 100.0 * double(bytes) / double(std::max<uint64_t>(limit, 1)));
    return std::string(text) + (bytes > limit ? " (does not fit)" : "");
  };
  const double triangles = double(std::max<uint64_t>(f.uniqueTriangles, 1));
  const auto perTriangle = [&](uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", double(bytes) / triangles);
    return std::string(text);
  };
  std::vector<std::string> lines;
  lines.push_back("against " + limitsName + ": " + mebibytes(limit) + " a binding (maxStorageBufferBindingSize " +
                  mebibytes(limits.maxStorageBufferBindingSize) + ", maxBufferSize " + mebibytes(limits.maxBufferSize) + ")");
  lines.push_back("blas        about " + mebibytes(f.blasExpectedBytes) + ", " + share(f.blasExpectedBytes) + ", at least " +
                  mebibytes(f.blasLeastBytes) + ", " + share(f.blasLeastBytes) + " (" + perTriangle(f.blasExpectedBytes) + " and " +
                  perTriangle(f.blasLeastBytes) + " bytes a unique triangle; spatial splits add up to 48 more where they fit)");
  lines.push_back("accel       " + mebibytes(f.accelBytes) + ", " + share(f.accelBytes) + " (" + thousands(f.instances) + " instances)");
  lines.push_back("scene data  " + mebibytes(f.sceneDataBytes()) + ", " + share(f.sceneDataBytes()) + "; at least " +
                  mebibytes(f.sceneDataLeastBytes()) + ", " + share(f.sceneDataLeastBytes()) + " with textures and the environment shrunk");
  lines.push_back("  geometry  " + mebibytes(f.geometryBytes()) + ", " + perTriangle(f.geometryBytes()) +
                  " bytes a unique triangle: indices " + perTriangle(f.indexBytes) + ", positions " +
                  perTriangle(f.positionBytes + f.motionPositionBytes) + ", normals " + perTriangle(f.normalBytes) + ", UVs " +
                  perTriangle(f.uvBytes) + ", colours " + perTriangle(f.colorBytes) + ", tangents " + perTriangle(f.tangentBytes) +
                  ", triangle materials " + perTriangle(f.triangleMaterialBytes));
  lines.push_back("  textures  " + mebibytes(f.textureBytes) + "; environment " + mebibytes(f.environmentBytes) +
                  "; materials and lights " + mebibytes(f.materialBytes + f.emissiveBytes));
  return lines;
}

}  // namespace rtwave
