// rtwave info: the WebGPU adapter (name, vendor, backend, type), its features and limits, and what
// the device rtwave creates on it gets. rtwave info SCENE: what a scene holds, without a GPU, and with
// --bvh the acceleration structures rtwave builds for it.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "frame_setup.h"
#include "rtwave/gpu/device.h"
#include "gpu/limits.h"
#include "gpu/strings.h"
#include "rtwave/accel/scene_accel.h"
#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "rtwave/trace/scene_footprint.h"

namespace rtwave::cli {

namespace {

void printAdapterInfo(const gpu::Device& device) {
  const gpu::AdapterInfo& a = device.adapterInfo();
  std::cout << "adapter:      " << a.name() << "\n"
            << "vendor:       " << a.vendor << " (0x" << std::hex << a.vendorId << ")" << std::dec << "\n"
            << "architecture: " << a.architecture << "\n"
            << "device:       " << a.device << " (0x" << std::hex << a.deviceId << ")" << std::dec << "\n"
            << "description:  " << a.description << "\n"
            << "backend:      " << gpu::backendName(a.backend) << "\n"
            << "type:         " << gpu::adapterTypeName(a.type) << "\n"
            << "subgroups:    " << a.subgroupMinSize << ".." << a.subgroupMaxSize << "\n";
  std::cout << "features (adapter):\n";
  for (WGPUFeatureName f : device.adapterFeatures())
    std::cout << "  " << gpu::featureName(f) << (device.hasFeature(f) ? "  [enabled]" : "") << "\n";
  std::cout << "limits (adapter / device):\n";
  const WGPULimits& al = device.adapterLimits();
  const WGPULimits& dl = device.limits();
#define RTWAVE_PRINT(type, field) \
  std::cout << "  " << std::left << std::setw(44) << #field << std::right << std::setw(12) << al.field \
            << " / " << dl.field << "\n";
  RTWAVE_WGPU_LIMITS(RTWAVE_PRINT)
#undef RTWAVE_PRINT
  for (const std::string& note : device.limitNotes()) std::cout << "note: " << note << "\n";
}


// Animations (name, keys' span, channels), skins (joints), morph targets, and what cannot be played.
void printAnimation(const SceneAnimation& a) {
  size_t morphed = 0, skinned = 0, targets = 0;
  for (const MeshDeformation& d : a.deformations) {
    morphed += !d.targets.empty();
    skinned += d.skin != kNoNode;
    targets += d.targets.size();
  }
  std::cout << "animations:   " << (a.animations.empty() ? std::string("none") : std::to_string(a.animations.size()) +
                                    " on one clock (--time SECONDS; --animation NAME|INDEX plays one)") << "\n";
  for (size_t i = 0; i < a.animations.size(); ++i) {
    const Animation& anim = a.animations[i];
    std::cout << "  " << i << (anim.name.empty() ? "" : " \"" + anim.name + "\"") << ": " << formatFloat(anim.start) << " .. "
              << formatFloat(anim.end) << " s, " << anim.channels.size() << " channels\n";
  }
  std::cout << "skins:        " << a.skins.size();
  for (size_t i = 0; i < a.skins.size() && i < 4; ++i) std::cout << (i ? ", " : " (") << a.skins[i].name << ": " << a.skins[i].joints.size() << " joints";
  if (a.skins.size() > 4) std::cout << ", and " << a.skins.size() - 4 << " more";
  std::cout << (a.skins.empty() ? "" : ")") << "; " << skinned << " skinned meshes\n";
  std::cout << "morphs:       " << morphed << " meshes with morph targets (" << targets << " targets)\n";
  if (!a.unplayable.empty()) {
    std::cout << "not played:   " << a.unplayable.size() << "\n";
    for (const std::string& line : a.unplayable) std::cout << "  " << line << "\n";
  }
}

void printSceneInfo(const std::string& name, const Scene& scene, const LoadWarnings& warnings) {
  std::cout << "scene:        " << name << "\n"
            << "meshes:       " << scene.meshes.size() << " (" << scene.meshTriangleCount() << " triangles)\n"
            << "instances:    " << scene.instances.size() << " (" << scene.instancedTriangleCount() << " triangles placed)\n";
  size_t emissive = 0, masked = 0, blended = 0, metallic = 0, normalMapped = 0, textured = 0;
  size_t transmissive = 0, volumes = 0, coated = 0, sheen = 0, unlit = 0;
  for (const Material& m : scene.materials) {
    emissive += m.emits();
    masked += m.alphaMode == AlphaMode::Mask;
    blended += m.alphaMode == AlphaMode::Blend;
    metallic += m.metallic > 0;
    normalMapped += m.normalTexture.present();
    textured += m.baseColorTexture.present();
    transmissive += m.transmission > 0 || m.diffuseTransmission > 0;
    volumes += m.thickness > 0;
    coated += m.clearcoat > 0;
    sheen += m.sheenColor.x > 0 || m.sheenColor.y > 0 || m.sheenColor.z > 0;
    unlit += m.unlit;
  }
  std::cout << "materials:    " << scene.materials.size() << " (" << textured << " textured, " << metallic << " metallic, "
            << emissive << " emissive, " << masked << " alpha-masked, " << blended << " alpha-blended, " << normalMapped
            << " normal-mapped, " << transmissive << " transmissive, " << volumes << " volumes, " << coated
            << " clearcoated, " << sheen << " with sheen, " << unlit << " unlit)\n";
  std::cout << "variants:     " << (scene.variants.empty() ? "none" : std::to_string(scene.variants.size()) + " (--variant NAME)") << "\n";
  for (const std::string& v : scene.variants) std::cout << "  " << v << "\n";
  printAnimation(scene.animation);
  uint64_t texels = 0;
  for (const Texture& t : scene.textures)
    if (!t.mips.empty()) texels += uint64_t(t.mips[0].width) * t.mips[0].height;
  std::cout << "textures:     " << scene.textures.size() << " (" << texels << " texels at full size)\n";
  for (size_t i = 0; i < scene.textures.size() && i < 16; ++i) {
    const Texture& t = scene.textures[i];
    if (t.mips.empty()) continue;
    std::cout << "  " << (t.name.empty() ? "texture " + std::to_string(i) : t.name) << ": " << t.mips[0].width << "x"
              << t.mips[0].height << (t.srgb ? " sRGB" : " linear") << "\n";
  }
  if (scene.textures.size() > 16) std::cout << "  ... and " << scene.textures.size() - 16 << " more\n";
  std::map<PunctualLight::Type, size_t> lights;
  for (const PunctualLight& l : scene.lights) ++lights[l.type];
  std::cout << "lights:       sun " << (scene.sun.enabled ? "towards " + formatVec(normalize(scene.sun.direction)) : std::string("off"))
            << "; environment "
            << (scene.environment.map.empty() ? "uniform " + formatVec(scene.environment.color * scene.environment.intensity)
                                              : "map " + std::to_string(scene.environment.map.width) + "x" +
                                                    std::to_string(scene.environment.map.height))
            << "; " << lights[PunctualLight::Type::Point] << " point, " << lights[PunctualLight::Type::Spot] << " spot, "
            << lights[PunctualLight::Type::Directional] << " directional; " << emissive << " emissive materials\n";
  const Aabb b = scene.worldBounds();
  const Vec3 size = b.hi - b.lo;
  std::cout << "bounds:       " << formatVec(b.lo) << " .. " << formatVec(b.hi) << " (size " << formatVec(size) << ")";
  const float largest = std::max({size.x, size.y, size.z});
  // glTF's unit is the metre: a model hundreds of units across was most likely made in centimetres
  // or millimetres.
  if (largest > 200) std::cout << "; " << largest << " units across: in metres that is large (a model in mm or cm?)";
  std::cout << "\n"
            << "camera:       --camera " << cameraOption(scene.camera)
            << (scene.cameraFramesBounds ? "  (none in the file: placed to frame the bounds)" : "") << "\n";
  if (warnings.messages.empty()) std::cout << "warnings:     none\n";
  else std::cout << "warnings:     " << warnings.messages.size() << "\n";
  for (const std::string& w : warnings.messages) std::cout << "  " << w << "\n";
}

std::string bytesText(uint64_t bytes) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  if (bytes < 10'000) out << bytes << " B";
  else if (bytes < 10'000'000) out << double(bytes) / 1e3 << " kB";
  else out << double(bytes) / 1e6 << " MB";
  return out.str();
}

// How the scene maps onto a device's bindings (SPEC §11), from the scene alone; and whether it fits.
void printFootprint(const Scene& scene, const SceneFootprint& footprint, const WGPULimits& limits, const std::string& limitsName,
                    const std::string& adapterName) {
  const std::vector<std::string> lines = describeSceneFootprint(footprint, limits, limitsName);
  for (size_t i = 0; i < lines.size(); ++i) std::cout << (i == 0 ? "gpu memory:   " : "  ") << lines[i] << "\n";
  try {
    requireSceneFits(scene, footprint, limits, adapterName);
    std::cout << "  fits: yes\n";
  } catch (const Error& e) {
    std::cout << "  fits: no: " << e.what() << "\n";
  }
}

// The BLAS of every instanced mesh and the PLOC TLAS, on the CPU (the GPU rebuilds the TLAS every
// frame, bit for bit the same). A scene that cannot be built says why.
void printAccelInfo(const Scene& scene, const SceneFootprint& footprint) {
  try {
    const SceneAccel accel = buildSceneAccel(scene, {}, TlasBuilder::Ploc);
    uint64_t nodes = 0, triangles = 0, leaves = 0, meshTriangles = 0;
    uint32_t deepest = 0;
    for (size_t m = 0; m < accel.blas.size(); ++m) {
      const Blas& b = accel.blas[m];
      nodes += b.nodes.size();
      triangles += b.triangles.size();
      if (!b.nodes.empty()) meshTriangles += scene.meshes[m].triangleCount();
      leaves += b.leafCount;
      deepest = std::max(deepest, b.maxDepth);
    }
    // Spatial splits put a triangle in every leaf it was cut into, one record each.
    std::cout << "blas:         " << nodes << " wide nodes (" << bytesText(nodes * sizeof(BlasNode)) << "), " << triangles
              << " triangle records (" << bytesText(triangles * sizeof(BvhTriangle)) << "; " << std::fixed
              << std::setprecision(1) << 100.0 * (double(triangles) / double(std::max<uint64_t>(meshTriangles, 1)) - 1.0)
              << "% more than the meshes' triangles, from spatial splits) in " << leaves << " leaves ("
              << std::fixed << std::setprecision(1) << double(triangles) / double(std::max<uint64_t>(leaves, 1))
              << " a leaf); deepest leaf " << deepest
              << " binary levels down; built in " << std::setprecision(2) << accel.blasBuildSeconds << " s\n"
              << std::defaultfloat;
    // What the GPU holds a unique triangle: its BLAS share and its geometry in the scene data.
    const uint64_t blasBytes = accel.blasRecords.size() * sizeof(BlasRecord);
    const double unique = double(std::max<uint64_t>(footprint.uniqueTriangles, 1));
    std::cout << "bytes:        " << std::fixed << std::setprecision(1) << double(blasBytes + footprint.geometryBytes()) / unique
              << " a unique triangle on the GPU (BLAS " << double(blasBytes) / unique << ", geometry "
              << double(footprint.geometryBytes()) / unique << "; textures and materials not counted)\n"
              << std::defaultfloat;
    // The sweep tree's depth is log2 of the padded instance count, which every TlasBuild records.
    std::cout << "tlas:         " << accel.tlas.instanceCount << " instances, rebuilt on the GPU every frame; ploc (the default): height "
              << accel.tlas.height << " after " << accel.tlas.plocRounds << " rounds; lbvh: depth " << accel.tlas.depth << "\n";
  } catch (const Error& e) {
    std::cout << "bvh:          not built: " << e.what() << "\n";
  }
}

}  // namespace

Command addInfoCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "info", "Print the WebGPU adapter, its features and its limits; or, given a SCENE, what the scene holds (no GPU needed)");
  auto adapter = std::make_shared<std::string>();
  auto scene = std::make_shared<std::string>();
  auto bvh = std::make_shared<bool>(false);
  CLI::Option* sceneOption = cmd->add_option("scene", *scene,
                  "triangle, cubes:N, atrium or a .gltf/.glb/.obj file: print its meshes, triangles, instances, materials, "
                  "textures, lights, world bounds, default camera (in --camera form) and the loader's warnings");
  cmd->add_flag("--bvh", *bvh,
               "with a SCENE: also build its acceleration structures on the CPU (the BLAS of each mesh and the "
               "TLAS) and print their sizes and depths")
      ->needs(sceneOption);
  cmd->add_option("--adapter", *adapter,
                  "cpu, gpu, or a substring of the adapter name (default: $RTWAVE_ADAPTER, else a GPU "
                  "if present, else the CPU adapter); with a SCENE, map the scene onto that device's limits "
                  "instead of WebGPU's defaults")
      ->option_text("cpu|gpu|NAME");
  return {cmd, [adapter, scene, bvh] {
            if (!scene->empty()) {
              LoadWarnings warnings;
              const Scene loaded = loadScene(*scene, &warnings);
              printSceneInfo(*scene, loaded, warnings);
              const SceneFootprint footprint = measureSceneFootprint(loaded);
              if (adapter->empty()) {
                printFootprint(loaded, footprint, webgpuDefaultLimits(), "WebGPU's default limits (--adapter for a device's)",
                               "any, at WebGPU's default limits");
              } else {
                gpu::DeviceOptions options;
                options.adapter = *adapter;
                const gpu::Device device = gpu::Device::create(options);
                printFootprint(loaded, footprint, device.limits(), "the limits of " + device.adapterInfo().name(),
                               device.adapterInfo().name());
              }
              if (*bvh) printAccelInfo(loaded, footprint);
              return 0;
            }
            gpu::DeviceOptions options;
            options.adapter = *adapter;
            printAdapterInfo(gpu::Device::create(options));
            return 0;
          }};
}

}  // namespace rtwave::cli
