// glTF 2.0 loading through tinygltf (Debian's libtinygltf-dev), with every accessor, buffer view and
// index checked before use so that a malformed file gives a SceneError instead of a crash.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_USE_CPP14
#include <tiny_gltf.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <optional>

#include <nlohmann/json.hpp>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "image/image_decode.h"
#include "scene/checked_size.h"
#include "scene/gltf_animation.h"
#include "scene/gltf_compression.h"
#include "scene/gltf_loader.h"
#include "scene/gltf_materials.h"
#include "scene/mesh_utils.h"

namespace rtwave {

namespace {

// What the meshopt-compressed buffer views of one file may decode to, together.
constexpr uint64_t kMaxDecodedViewBytes = uint64_t{1} << 30;

class GltfReader {
 public:
  GltfReader(const std::string& file, const tinygltf::Model& model, Scene& scene,
             const std::map<std::string, std::string>& unreadableFiles, LoadWarnings* warnings)
      : file_(file), model_(model), scene_(scene), unreadableFiles_(unreadableFiles), warnings_(warnings),
        quantized_(std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_mesh_quantization") != model.extensionsUsed.end()) {}

  void read() {
    readMaterials();
    scene_.animation = readGltfAnimation(
        model_, [this](int a, const std::string& what, int n) { return readFloats(a, what, n); },
        [this](const std::string& what) { warn(what); });
    std::vector<int> roots;
    if (model_.scenes.empty()) {
      // No scene: every node without a parent is a root.
      std::vector<bool> isChild(model_.nodes.size(), false);
      for (const auto& node : model_.nodes)
        for (int child : node.children)
          if (child >= 0 && size_t(child) < isChild.size()) isChild[child] = true;
      for (size_t i = 0; i < model_.nodes.size(); ++i)
        if (!isChild[i]) roots.push_back(int(i));
    } else {
      const int sceneIndex = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (size_t(sceneIndex) >= model_.scenes.size()) fail("default scene " + std::to_string(sceneIndex) + " does not exist");
      roots = model_.scenes[sceneIndex].nodes;
    }
    if (roots.empty())
      fail(model_.nodes.empty() ? "the file has no nodes, so nothing places a mesh (nothing to render)"
                                : "the scene lists no nodes (nothing to render)");
    // Nodes may share children (a DAG), so a small file can place 2^40 instances: count them first,
    // in time linear in the file, and refuse before building any.
    instancesUnder_.assign(model_.nodes.size(), kUncounted);
    uint64_t total = 0;
    for (int root : roots) total = std::min<uint64_t>(total + instancesUnder(root, 0), kMaxInstances + 1);
    if (total > kMaxInstances)
      fail("the node graph places more than " + std::to_string(kMaxInstances) +
           " mesh instances (rtwave's instance limit; nodes sharing children multiply)");
    for (int root : roots) visitNode(root, Mat3x4::identity(), 0);
    if (scene_.instances.empty()) {
      // The warnings are lost with the scene, so the reason goes into the error.
      std::string why;
      if (!skippedPrimitives_.empty())
        why = " (" + skippedPrimitives_.front() +
              (skippedPrimitives_.size() > 1 ? "; and " + std::to_string(skippedPrimitives_.size() - 1) + " more primitives" : "") + ")";
      fail("no triangle meshes reachable from the scene's nodes" + why);
    }
    lightBelow_.assign(model_.nodes.size(), kUnknown);
    for (int root : roots) placeLights(root, Mat3x4::identity(), 0);
    cameraBelow_.assign(model_.nodes.size(), kUnknown);
    for (int root : roots)
      if (!camera_ && findCamera(root, Mat3x4::identity(), 0)) break;
    finishAnimation();
    if (suppressedWarnings_ > 0 && warnings_ != nullptr)
      warnings_->messages.push_back(file_ + ": " + std::to_string(suppressedWarnings_) + " more warnings like these");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw SceneError(file_ + ": " + what); }
  // At most kMaxWarnings messages: a hostile file could otherwise repeat one a million times.
  void warn(const std::string& what) {
    if (warnings_ == nullptr) return;
    if (warned_ >= kMaxWarnings) {
      ++suppressedWarnings_;
      return;
    }
    ++warned_;
    warnings_->messages.push_back(file_ + ": " + what);
  }

  // A primitive left out: a warning, kept for the error if nothing else is left.
  void skipped(const std::string& what) {
    if (skippedPrimitives_.size() < kMaxWarnings) skippedPrimitives_.push_back(what);
    warn(what + "; skipped");
  }

  static std::string modeName(int mode) {
    static const char* names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    if (mode >= 0 && mode < 4) return std::string(names[mode]) + " (mode " + std::to_string(mode) + ")";
    return "mode " + std::to_string(mode) + " (not a glTF 2.0 primitive mode)";
  }

  // glTF 2.0's triangle strips and fans as a triangle list, in the winding the specification gives:
  // strip triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2}), fan triangle i is (v_{i+1}, v_{i+2}, v_0).
  // Degenerate triangles (a repeated index: how strips are joined) are dropped.
  static std::vector<uint32_t> triangulate(int mode, const std::vector<uint32_t>& v) {
    std::vector<uint32_t> out;
    if (v.size() < 3) return out;
    out.reserve((v.size() - 2) * 3);
    for (size_t i = 0; i + 2 < v.size(); ++i) {
      uint32_t a, b, c;
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        a = v[i], b = v[i + 1 + i % 2], c = v[i + 2 - i % 2];
      } else {
        a = v[i + 1], b = v[i + 2], c = v[0];
      }
      if (a == b || b == c || a == c) continue;
      out.insert(out.end(), {a, b, c});
    }
    return out;
  }

  // Instances follow their nodes when something animates; a scene where nothing moves keeps no
  // animation data (static scenes pay nothing).
  void finishAnimation() {
    SceneAnimation& anim = scene_.animation;
    if (!anim.moves()) {
      std::vector<std::string> unplayable = std::move(anim.unplayable);
      anim = {};
      anim.unplayable = std::move(unplayable);
      return;
    }
    anim.instanceNode = std::move(instanceNode_);
    anim.cameraNode = cameraNode_;
    scene_.dropUnusedMeshes();  // a mesh only deforming nodes use was copied for each of them
  }

  // Every image the materials use, sized from its header before any is decoded: a file whose images
  // would pass the budget together is refused before it allocates for one of them.
  void checkImageBudget() {
    ImageBudget budget;
    std::set<std::pair<int, bool>> seen;  // (image, sRGB): the decodes textureFor will make
    auto charge = [&](int textureIndex, bool srgb) {
      if (textureIndex < 0 || size_t(textureIndex) >= model_.textures.size()) return;  // textureFor names it
      const int source = textureSource(int(textureIndex));
      if (source < 0 || size_t(source) >= model_.images.size() || !seen.insert({source, srgb}).second) return;
      const tinygltf::Image& image = model_.images[size_t(source)];
      const std::string what = imageName(image, source);
      budget.charge(declaredImageBytes(encodedBytes(image, what), file_ + ": " + what), file_ + ": " + what);
    };
    for (const tinygltf::Material& m : model_.materials)
      for (const GltfTextureUse& use : gltfMaterialTextures(m)) charge(use.texture, use.srgb);
  }

  static std::string imageName(const tinygltf::Image& image, int source) {
    return "image " + std::to_string(source) + (image.uri.empty() || image.uri.rfind("data:", 0) == 0 ? "" : " (\"" + image.uri + "\")");
  }

  void readMaterials() {
    checkImageBudget();
    std::set<std::string> ignored;
    GltfMaterialContext context{file_, scene_,
                                [this](int index, bool srgb, const std::string& material) { return textureFor(index, material, srgb); },
                                ignored};
    for (const tinygltf::Material& m : model_.materials) scene_.materials.push_back(readGltfMaterial(m, context));
    for (const std::string& name : ignored) warn("material feature not supported, ignored: " + name);
    scene_.variants = gltfVariantNames(model_);
  }

  uint32_t defaultMaterial() {
    if (defaultMaterial_ < 0) {
      defaultMaterial_ = int(scene_.materials.size());
      scene_.materials.push_back(Material::gltfDefault());
    }
    return uint32_t(defaultMaterial_);
  }

  // An image's encoded bytes: its buffer view's, checked against the buffer as it is held (meshopt
  // views decoded), or what its URI held.
  std::span<const uint8_t> encodedBytes(const tinygltf::Image& image, const std::string& what) {
    if (image.bufferView >= 0) {
      if (size_t(image.bufferView) >= model_.bufferViews.size())
        fail(what + ": buffer view " + std::to_string(image.bufferView) + " does not exist");
      const tinygltf::BufferView& view = model_.bufferViews[size_t(image.bufferView)];
      if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
        fail(what + ": buffer view " + std::to_string(image.bufferView) + " refers to missing buffer " + std::to_string(view.buffer));
      const tinygltf::Buffer& buffer = model_.buffers[size_t(view.buffer)];
      if (!rangeFits(view.byteOffset, view.byteLength, buffer.data.size()))
        fail(what + ": its buffer view " + std::to_string(image.bufferView) + " (offset " + std::to_string(view.byteOffset) + ", " +
             std::to_string(view.byteLength) + " bytes) runs past the end of buffer " + std::to_string(view.buffer) + " (" +
             std::to_string(buffer.data.size()) + " bytes as read)");
      return {buffer.data.data() + view.byteOffset, view.byteLength};
    }
    if (image.image.empty()) {
      const auto why = unreadableFiles_.find(tinygltf::dlib::urldecode(image.uri));
      fail(what + " could not be read" +
           (why != unreadableFiles_.end() ? ": \"" + why->first + "\" " + why->second + " (URIs resolve against the glTF file's folder)"
                                          : ""));
    }
    return image.image;
  }

  // The image a texture shows: its EXT_texture_webp source where it has one (the native build decodes
  // WebP), else its core source (a KHR_texture_basisu texture's fallback, when it has one).
  int textureSource(int textureIndex) const {
    const tinygltf::Texture& texture = model_.textures[size_t(textureIndex)];
    if (const auto it = texture.extensions.find("EXT_texture_webp"); it != texture.extensions.end() && it->second.Has("source")) {
      const tinygltf::Value& source = it->second.Get("source");
      const double d = source.IsNumber() ? source.GetNumberAsDouble() : -1;
      if (d >= 0 && d < double(model_.images.size()) && d == std::floor(d)) return int(d);
    }
    return texture.source;
  }

  // `srgb`: colour data (base colour, emission); false for data (metallic-roughness).
  int32_t textureFor(int textureIndex, const std::string& materialName, bool srgb) {
    if (size_t(textureIndex) >= model_.textures.size())
      fail("material \"" + materialName + "\" uses texture " + std::to_string(textureIndex) + ", which does not exist");
    const int source = textureSource(textureIndex);
    if (source < 0 || size_t(source) >= model_.images.size())
      fail("texture " + std::to_string(textureIndex) + " has no valid image source" +
           (model_.textures[size_t(textureIndex)].extensions.count("KHR_texture_basisu")
                ? std::string(": it has only a KHR_texture_basisu (KTX2) image, which rtwave does not decode (Debian has no "
                              "KTX2/Basis Universal decoder); re-export it with PNG, JPEG or WebP textures")
                : std::string()));
    if (auto it = imageToTexture_.find({source, srgb}); it != imageToTexture_.end()) return it->second;
    const tinygltf::Image& image = model_.images[source];
    const std::string what = imageName(image, source);
    DecodedImage decoded = decodeImage(encodedBytes(image, what), imageBudget_, file_ + ": " + what);
    Texture tex;
    tex.name = image.name.empty() ? image.uri : image.name;
    if (tex.name.rfind("data:", 0) == 0) tex.name = "image " + std::to_string(source);
    tex.srgb = srgb;
    Texture::Level level;
    level.width = decoded.width;
    level.height = decoded.height;
    level.rgba = std::move(decoded.rgba);
    tex.mips.push_back(std::move(level));
    tex.generateMips();
    const int32_t index = int32_t(scene_.textures.size());
    scene_.textures.push_back(std::move(tex));
    imageToTexture_[{source, srgb}] = index;
    return index;
  }

  // The node's local transform; nullopt when it is not finite (a zero quaternion, an infinite or NaN
  // value, or a product that overflows float).
  static std::optional<Mat3x4> nodeTransform(const tinygltf::Node& node) {
    // The matrix the animations pose too (NodeTransform::toMatrix), so a node at rest and at time 0 agree.
    const NodeTransform t = gltfNodeTransform(node);
    if (!t.hasMatrix) {
      const Vec4 q = t.rotation;
      const double n = std::sqrt(double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z + double(q.w) * q.w);
      if (!(n > 0) || !std::isfinite(n)) return std::nullopt;
    }
    const Mat3x4 local = t.toMatrix();
    if (!local.finite()) return std::nullopt;
    return local;
  }

  // Mesh instances in the subtree of node `index`, at most kMaxInstances + 1 (memoised: linear time
  // even when nodes share children). Fails on a missing node or a cycle.
  uint64_t instancesUnder(int index, int depth) {
    if (index < 0 || size_t(index) >= model_.nodes.size()) fail("node " + std::to_string(index) + " does not exist");
    uint64_t& memo = instancesUnder_[size_t(index)];
    if (memo == kVisiting) fail("the node hierarchy has a cycle through node " + std::to_string(index));
    if (memo != kUncounted) return memo;
    if (depth > kMaxNodeDepth) fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    memo = kVisiting;
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    uint64_t count = 0;
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model_.meshes.size())
        fail("node " + std::to_string(index) + " uses mesh " + std::to_string(node.mesh) + ", which does not exist");
      if (meshFor(node.mesh) >= 0) count = 1;
    }
    for (int child : node.children) count = std::min<uint64_t>(count + instancesUnder(child, depth + 1), kMaxInstances + 1);
    instancesUnder_[size_t(index)] = count;
    return count;
  }

  // `depth` is checked here too: the count memoises a node at the depth it was first reached, and a
  // deeper path to it must not recurse past the limit.
  // The file's first perspective camera (depth first from the scene's roots), as rtwave's camera.
 public:
  [[nodiscard]] const std::optional<Camera>& camera() const { return camera_; }

 private:
  enum : uint8_t { kUnknown, kNo, kYes, kSearching };
  // Whether a perspective camera hangs below node `index` (memoised, so shared children cost once).
  bool hasCameraBelow(int index, int depth) {
    if (index < 0 || size_t(index) >= model_.nodes.size() || depth > kMaxNodeDepth) return false;
    uint8_t& known = cameraBelow_[size_t(index)];
    if (known == kYes || known == kNo) return known == kYes;
    if (known == kSearching) return false;  // a cycle (already reported by the instance count)
    known = kSearching;
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    bool found = node.camera >= 0 && size_t(node.camera) < model_.cameras.size() &&
                 model_.cameras[size_t(node.camera)].type == "perspective";
    for (int child : node.children) found = hasCameraBelow(child, depth + 1) || found;
    known = found ? kYes : kNo;
    return found;
  }

  // The KHR_lights_punctual light a node carries, or -1.
  int nodeLight(const tinygltf::Node& node) const {
    const auto it = node.extensions.find("KHR_lights_punctual");
    if (it == node.extensions.end() || !it->second.Has("light") || !it->second.Get("light").IsNumber()) return -1;
    const int light = it->second.Get("light").GetNumberAsInt();
    return light >= 0 && size_t(light) < model_.lights.size() ? light : -1;
  }

  bool hasLightBelow(int index, int depth) {
    if (index < 0 || size_t(index) >= model_.nodes.size() || depth > kMaxNodeDepth) return false;
    uint8_t& known = lightBelow_[size_t(index)];
    if (known == kYes || known == kNo) return known == kYes;
    if (known == kSearching) return false;
    known = kSearching;
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    bool found = nodeLight(node) >= 0;
    for (int child : node.children) found = hasLightBelow(child, depth + 1) || found;
    known = found ? kYes : kNo;
    return found;
  }

  // Every light placed by the node graph, up to kMaxPunctualLights (and a bounded walk: nodes that share
  // children could place lights 2^40 times).
  void placeLights(int index, const Mat3x4& parent, int depth) {
    if (warnedLights_ || !hasLightBelow(index, depth)) return;
    if (++lightVisits_ > kMaxLightVisits) {
      warn("the node graph places more than " + std::to_string(kMaxPunctualLights) + " punctual lights; the rest are ignored");
      warnedLights_ = true;
      return;
    }
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    const std::optional<Mat3x4> local = nodeTransform(node);
    if (!local) return;
    const Mat3x4 world = parent * *local;
    if (const int l = nodeLight(node); l >= 0) {
      if (scene_.lights.size() >= kMaxPunctualLights) {
        warn("the node graph places more than " + std::to_string(kMaxPunctualLights) + " punctual lights; the rest are ignored");
        warnedLights_ = true;
        return;
      }
      const tinygltf::Light& in = model_.lights[size_t(l)];
      PunctualLight out;
      if (in.type == "spot") out.type = PunctualLight::Type::Spot;
      else if (in.type == "directional") out.type = PunctualLight::Type::Directional;
      else if (in.type != "point") {
        warn("light " + std::to_string(l) + " has the unknown type \"" + in.type + "\"; ignored");
        return;
      }
      const Vec3 color = in.color.size() == 3 ? Vec3{float(in.color[0]), float(in.color[1]), float(in.color[2])} : Vec3{1, 1, 1};
      out.intensity = color * float(in.intensity);
      out.position = world.transformPoint({0, 0, 0});
      out.direction = normalize(world.transformVector({0, 0, -1}));
      out.range = float(std::max(0.0, in.range));
      out.innerConeAngle = float(in.spot.innerConeAngle);
      out.outerConeAngle = float(in.spot.outerConeAngle);
      if (isFinite(out.intensity) && isFinite(out.position) && isFinite(out.direction) && std::isfinite(out.range))
        scene_.lights.push_back(out);
      else
        warn("light " + std::to_string(l) + " (node " + std::to_string(index) + ") is not finite; ignored");
    }
    for (int child : node.children) placeLights(child, world, depth + 1);
  }

  bool findCamera(int index, const Mat3x4& parent, int depth) {
    if (!hasCameraBelow(index, depth)) return false;
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    const std::optional<Mat3x4> local = nodeTransform(node);
    if (!local) return false;
    const Mat3x4 world = parent * *local;
    if (node.camera >= 0 && model_.cameras[size_t(node.camera)].type == "perspective") {
      // glTF cameras look down their local -Z with +Y up.
      const double yfov = model_.cameras[size_t(node.camera)].perspective.yfov;
      Camera c;
      c.eye = world.transformPoint({0, 0, 0});
      const Vec3 forward = normalize(world.transformVector({0, 0, -1}));
      c.target = c.eye + forward;
      c.up = normalize(world.transformVector({0, 1, 0}));
      c.fovYDegrees = float(yfov * 180.0 / 3.14159265358979);
      if (isFinite(c.eye) && isFinite(forward) && isFinite(c.up) && c.fovYDegrees > 0 && c.fovYDegrees < 180 &&
          length(cross(forward, c.up)) > 1e-6f) {
        camera_ = c;
        cameraNode_ = uint32_t(index);
        return true;
      }
      warn("camera " + std::to_string(node.camera) + " (node " + std::to_string(index) + ") is degenerate; ignored");
    }
    for (int child : node.children)
      if (findCamera(child, world, depth + 1)) return true;
    return false;
  }

  void visitNode(int index, const Mat3x4& parent, int depth) {
    if (instancesUnder_[size_t(index)] == 0) return;  // nothing to place below
    if (depth > kMaxNodeDepth) fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    const std::optional<Mat3x4> local = nodeTransform(node);
    const Mat3x4 world = local ? parent * *local : Mat3x4{};
    if (!local || !world.finite()) {
      warn("node " + std::to_string(index) +
           " has a transform that is not finite (a zero quaternion, or an infinite or NaN value); it and its children are skipped");
      return;
    }
    if (node.mesh >= 0) {
      const int meshIndex = meshFor(node.mesh);
      if (meshIndex >= 0) {
        if (std::abs(world.determinant()) < 1e-30 || !world.inverse().finite())
          warn("node " + std::to_string(index) + " has a singular transform; skipped");
        else if (!transformAabb(world, meshBounds(meshIndex)).finite())
          warn("node " + std::to_string(index) + " places its mesh beyond the range of float coordinates; skipped");
        else
          placeMesh(index, meshIndex, world);
      }
    }
    for (int child : node.children) visitNode(child, world, depth + 1);
  }

  // An instance of mesh `meshIndex` at node `index`. A node that skins or morphs its mesh gets a copy
  // of its own (a MeshDeformation): the vertices move per node. A skinned mesh's vertices are posed in
  // world space, so its instance is the identity.
  void placeMesh(int index, int meshIndex, const Mat3x4& world) {
    const tinygltf::Node& node = model_.nodes[size_t(index)];
    SceneAnimation& anim = scene_.animation;
    const MeshMotion& motion = meshMotion_[meshIndex];
    const bool nodesKnown = !anim.nodes.empty();
    const bool skinned = nodesKnown && node.skin >= 0 && size_t(node.skin) < anim.skins.size() &&
                         !anim.skins[size_t(node.skin)].joints.empty() && motion.influences > 0;
    if (nodesKnown && node.skin >= 0 && !skinned)
      anim.unplayable.push_back("node " + std::to_string(index) + "'s skin " + std::to_string(node.skin) +
                                (motion.influences == 0 ? " has no JOINTS_0/WEIGHTS_0 in its mesh" : " cannot be played") +
                                ": the mesh stays at rest");
    const bool morphed = nodesKnown && !motion.targets.empty();
    // Each deforming node copies its mesh: a file whose nodes share one could otherwise multiply it
    // a million times. Past the budget, nodes show the mesh at rest.
    // Counted with its targets' deltas: each is copied too.
    const size_t vertices = scene_.meshes[size_t(meshIndex)].positions.size() * (1 + motion.targets.size());
    if ((skinned || morphed) && deformedVertices_ + vertices > kMaxDeformedVertices) {
      if (!warnedDeformBudget_)
        anim.unplayable.push_back("node " + std::to_string(index) + " and later deforming nodes stay at rest: their copies would pass " +
                                  std::to_string(kMaxDeformedVertices) + " deformed vertices and morph deltas");
      warnedDeformBudget_ = true;
      scene_.instances.push_back({uint32_t(meshIndex), world, uint32_t(index), 0xFF});
      instanceNode_.push_back(uint32_t(index));
      return;
    }
    if (!skinned && !morphed) {
      scene_.instances.push_back({uint32_t(meshIndex), world, uint32_t(index), 0xFF});
      instanceNode_.push_back(uint32_t(index));
      return;
    }
    deformedVertices_ += vertices;
    MeshDeformation d;
    d.mesh = uint32_t(scene_.meshes.size());
    d.instance = uint32_t(scene_.instances.size());
    d.node = uint32_t(index);
    Mesh copy = scene_.meshes[size_t(meshIndex)];
    d.restPositions = copy.positions;
    d.restNormals = copy.normals;
    d.restTangents = copy.tangents;
    d.targets = motion.targets;
    if (skinned) {
      d.skin = uint32_t(node.skin);
      const uint32_t joints = uint32_t(anim.skins[d.skin].joints.size());
      d.influences = motion.influences;
      d.joints = motion.joints;
      d.weights = motion.weights;
      size_t outOfRange = 0;
      for (size_t v = 0; v < copy.positions.size(); ++v) {
        double sum = 0;
        for (uint32_t k = 0; k < d.influences; ++k) {
          const size_t i = v * d.influences + k;
          if (d.joints[i] >= joints && d.weights[i] != 0) ++outOfRange, d.weights[i] = 0;
          sum += std::max(0.0f, d.weights[i]);
        }
        for (uint32_t k = 0; k < d.influences; ++k) {
          const size_t i = v * d.influences + k;
          d.weights[i] = sum > 0 ? float(std::max(0.0f, d.weights[i]) / sum) : (k == 0 ? 1.0f : 0.0f);
          if (sum == 0 && k == 0) d.joints[i] = joints;  // no weight: follows the mesh node
        }
      }
      if (outOfRange > 0)
        warn("node " + std::to_string(index) + ": " + std::to_string(outOfRange) + " skin influences name joints past skin " +
             std::to_string(node.skin) + "'s " + std::to_string(joints) + "; ignored");
    }
    scene_.meshes.push_back(std::move(copy));
    scene_.instances.push_back({d.mesh, skinned ? Mat3x4::identity() : world, uint32_t(index), 0xFF});
    instanceNode_.push_back(skinned ? kNoNode : uint32_t(index));
    anim.deformations.push_back(std::move(d));
  }

  const Aabb& meshBounds(int meshIndex) {
    if (meshBounds_.size() <= size_t(meshIndex)) meshBounds_.resize(size_t(meshIndex) + 1);
    Aabb& box = meshBounds_[size_t(meshIndex)];
    if (box.empty())
      for (const Vec3& p : scene_.meshes[size_t(meshIndex)].positions) box.grow(p);
    return box;
  }

  // Our mesh for glTF mesh `index` (its triangle primitives merged), or -1 when it has no triangles.
  int meshFor(int index) {
    if (auto it = gltfToMesh_.find(index); it != gltfToMesh_.end()) return it->second;
    const tinygltf::Mesh& in = model_.meshes[index];
    Mesh out;
    out.name = in.name.empty() ? "mesh" + std::to_string(index) : in.name;
    bool anyNormals = false, anyUvs = false, anyColors = false, anyTangents = false, missingNormals = false;
    if (in.primitives.empty())
      skipped("mesh " + std::to_string(index) + " (\"" + in.name + "\") has no primitives (\"primitives\" must be a non-empty array)");
    for (size_t p = 0; p < in.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = in.primitives[p];
      const std::string where = "mesh " + std::to_string(index) + " (\"" + in.name + "\") primitive " + std::to_string(p);
      // Draco decodes to a triangle list whatever the mode says.
      const bool draco = prim.extensions.count("KHR_draco_mesh_compression") != 0;
      const int mode = prim.mode == -1 || draco ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        skipped(where + " is " + modeName(mode) + ", not triangles");
        continue;
      }
      PrimitiveData data = readPrimitive(prim, where);
      pendingMotion_.push_back({std::move(data.targets), data.influences, std::move(data.joints), std::move(data.weights)});
      const uint32_t base = uint32_t(out.positions.size());
      const size_t vertexCount = data.positions.size();
      out.positions.insert(out.positions.end(), data.positions.begin(), data.positions.end());
      anyNormals = anyNormals || !data.normals.empty();
      missingNormals = missingNormals || data.normals.empty();
      anyUvs = anyUvs || !data.uvs.empty();
      anyTangents = anyTangents || !data.tangents.empty();
      anyColors = anyColors || !data.colors.empty();
      // Attributes are kept per vertex for all primitives; gaps are filled below.
      pendingNormals_.push_back(std::move(data.normals));
      pendingUvs_.push_back(std::move(data.uvs));
      pendingColors_.push_back(std::move(data.colors));
      pendingTangents_.push_back(std::move(data.tangents));
      std::vector<uint32_t> indices = std::move(data.indices);
      if (mode == TINYGLTF_MODE_TRIANGLES && indices.size() % 3 != 0)
        fail(where + ": " + std::to_string(indices.size()) + " indices is not a multiple of 3");
      for (size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= vertexCount)
          fail(where + ": index " + std::to_string(indices[i]) + " at position " + std::to_string(i) +
               " is out of range (" + std::to_string(vertexCount) + " vertices)");
      uint32_t material = prim.material >= 0 ? uint32_t(prim.material) : defaultMaterial();
      if (prim.material >= 0 && size_t(prim.material) >= model_.materials.size())
        fail(where + " uses material " + std::to_string(prim.material) + ", which does not exist");
      if (mode != TINYGLTF_MODE_TRIANGLES) indices = triangulate(mode, indices);
      for (uint32_t i : indices) out.indices.push_back(base + i);
      Mesh::VariantMaterials variants{uint32_t(out.triangleMaterial.size()), uint32_t(indices.size() / 3), material,
                                      gltfPrimitiveVariants(model_, prim, where)};
      if (!variants.variantMaterial.empty()) out.variantMaterials.push_back(std::move(variants));
      out.triangleMaterial.insert(out.triangleMaterial.end(), indices.size() / 3, material);
      pendingCounts_.push_back(vertexCount);
    }
    // Merge per-primitive attributes; a primitive without them gets computed normals / zero UVs.
    if (anyNormals || missingNormals) {
      std::vector<Vec3> computed = computeVertexNormals(out);
      size_t at = 0;
      for (size_t p = 0; p < pendingCounts_.size(); ++p) {
        for (size_t i = 0; i < pendingCounts_[p]; ++i, ++at)
          out.normals.push_back(pendingNormals_[p].empty() ? computed[at] : pendingNormals_[p][i]);
      }
    }
    if (anyUvs) {
      for (size_t p = 0; p < pendingCounts_.size(); ++p)
        for (size_t i = 0; i < pendingCounts_[p]; ++i)
          out.uvs.push_back(pendingUvs_[p].empty() ? Vec2{} : pendingUvs_[p][i]);
    }
    if (anyColors) {
      for (size_t p = 0; p < pendingCounts_.size(); ++p)
        for (size_t i = 0; i < pendingCounts_[p]; ++i)
          out.colors.push_back(pendingColors_[p].empty() ? Vec4{1, 1, 1, 1} : pendingColors_[p][i]);
    }
    // Normal maps need tangents: the file's, or generated from the UVs (for every vertex of the mesh
    // when any primitive lacks them, so the frame is consistent).
    bool normalMapped = false;
    for (uint32_t m : out.triangleMaterial) {
      const Material& mat = scene_.materials[m];
      normalMapped = normalMapped || mat.normalTexture.present() || mat.clearcoatNormalTexture.present() || mat.anisotropyStrength > 0;
    }
    bool allTangents = anyTangents;
    for (const auto& t : pendingTangents_) allTangents = allTangents && !t.empty();
    if (allTangents) {
      for (const auto& t : pendingTangents_) out.tangents.insert(out.tangents.end(), t.begin(), t.end());
    } else if (normalMapped) {
      out.tangents = computeVertexTangents(out);
    }
    MeshMotion motion = mergeMotion();
    pendingNormals_.clear();
    pendingUvs_.clear();
    pendingColors_.clear();
    pendingTangents_.clear();
    pendingCounts_.clear();
    pendingMotion_.clear();
    int result = -1;
    if (!out.indices.empty()) {
      result = int(scene_.meshes.size());
      scene_.meshes.push_back(std::move(out));
      meshMotion_[result] = std::move(motion);
    }
    gltfToMesh_[index] = result;
    return result;
  }

  struct PrimitiveData {
    std::vector<Vec3> positions, normals;
    std::vector<Vec2> uvs;
    std::vector<Vec4> tangents, colors;
    std::vector<uint32_t> indices;  // as the primitive's mode lists them, each < positions.size()
    std::vector<MeshDeformation::Target> targets;
    uint32_t influences = 0;        // JOINTS_n/WEIGHTS_n: 4 per set, per vertex
    std::vector<uint32_t> joints;
    std::vector<float> weights;
  };

  // What makes a mesh's vertices move, merged over its primitives (zeros where one lacks it).
  struct MeshMotion {
    std::vector<MeshDeformation::Target> targets;
    uint32_t influences = 0;
    std::vector<uint32_t> joints;
    std::vector<float> weights;
  };

  // The pending primitives' motion over the mesh's `vertexCount` vertices.
  MeshMotion mergeMotion() const {
    MeshMotion m;
    size_t targets = 0;
    for (const MeshMotion& p : pendingMotion_) {
      targets = std::max(targets, p.targets.size());
      m.influences = std::max(m.influences, p.influences);
    }
    m.targets.resize(targets);
    using Deltas = std::vector<Vec3> MeshDeformation::Target::*;
    for (size_t t = 0; t < targets; ++t)
      for (Deltas attribute : {&MeshDeformation::Target::positions, &MeshDeformation::Target::normals,
                               &MeshDeformation::Target::tangents}) {
        const auto has = [&](const MeshMotion& p) { return t < p.targets.size() && !(p.targets[t].*attribute).empty(); };
        if (std::none_of(pendingMotion_.begin(), pendingMotion_.end(), has)) continue;
        std::vector<Vec3>& out = m.targets[t].*attribute;
        for (size_t p = 0; p < pendingMotion_.size(); ++p) {
          if (has(pendingMotion_[p])) {
            const std::vector<Vec3>& in = pendingMotion_[p].targets[t].*attribute;
            out.insert(out.end(), in.begin(), in.end());
          } else {
            out.insert(out.end(), pendingCounts_[p], Vec3{});
          }
        }
      }
    if (m.influences > 0)
      for (size_t p = 0; p < pendingMotion_.size(); ++p) {
        const MeshMotion& pm = pendingMotion_[p];
        for (size_t v = 0; v < pendingCounts_[p]; ++v)
          for (uint32_t k = 0; k < m.influences; ++k) {
            const bool has = k < pm.influences;
            m.joints.push_back(has ? pm.joints[v * pm.influences + k] : 0u);
            m.weights.push_back(has ? pm.weights[v * pm.influences + k] : 0.0f);
          }
      }
    return m;
  }

  // Morph targets and skin influences of a primitive with accessors (the vertex count known).
  void readMotion(const tinygltf::Primitive& prim, const std::string& where, PrimitiveData& d) const {
    const size_t vertexCount = d.positions.size();
    for (size_t t = 0; t < prim.targets.size(); ++t) {
      MeshDeformation::Target target;
      const std::string what = where + " target " + std::to_string(t);
      for (const auto& [name, acc] : prim.targets[t]) {
        std::vector<Vec3>* into = name == "POSITION" ? &target.positions : name == "NORMAL" ? &target.normals
                                  : name == "TANGENT" ? &target.tangents : nullptr;
        if (into == nullptr) continue;
        // Targets may share one accessor: a small file could otherwise ask for any number of copies.
        morphDeltas_ += vertexCount;
        if (morphDeltas_ > kMaxMorphDeltas)
          fail(what + ": the file's morph targets hold more than " + std::to_string(kMaxMorphDeltas) +
               " vertex deltas (rtwave's limit, " + std::to_string(kMaxMorphDeltas * 12 >> 20) + " MiB)");
        *into = readVec<Vec3, 3>(acc, what + " " + name, quantized_ && name == "POSITION");
        if (into->size() != vertexCount) fail(what + ": " + name + " count differs from POSITION count");
      }
      d.targets.push_back(std::move(target));
    }
    for (uint32_t set = 0;; ++set) {
      const auto joints = prim.attributes.find("JOINTS_" + std::to_string(set));
      const auto weights = prim.attributes.find("WEIGHTS_" + std::to_string(set));
      if (joints == prim.attributes.end() || weights == prim.attributes.end()) break;
      const std::string what = where + " JOINTS_" + std::to_string(set);
      const tinygltf::Accessor& j = accessor(joints->second, what);
      if (j.type != TINYGLTF_TYPE_VEC4 || j.normalized ||
          (j.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && j.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT))
        fail(what + ": expected a VEC4 of unsigned bytes or shorts");
      if (accessor(weights->second, where + " WEIGHTS").type != TINYGLTF_TYPE_VEC4) fail(where + " WEIGHTS_" + std::to_string(set) + ": expected a VEC4 accessor");
      const std::vector<float> jf = readFloats(joints->second, what, 4, true);
      const std::vector<float> wf = readFloats(weights->second, where + " WEIGHTS_" + std::to_string(set), 4);
      if (jf.size() != 4 * vertexCount || wf.size() != 4 * vertexCount) fail(what + ": count differs from POSITION count");
      d.influences += 4;
      d.joints.insert(d.joints.end(), jf.begin(), jf.end());  // per set; interleaved below
      d.weights.insert(d.weights.end(), wf.begin(), wf.end());
    }
    if (d.influences > 4) {  // set-major to vertex-major
      const uint32_t sets = d.influences / 4;
      std::vector<uint32_t> joints(d.joints.size());
      std::vector<float> weights(d.weights.size());
      for (uint32_t s = 0; s < sets; ++s)
        for (size_t v = 0; v < vertexCount; ++v)
          for (int k = 0; k < 4; ++k) {
            joints[v * d.influences + s * 4 + k] = d.joints[(s * vertexCount + v) * 4 + k];
            weights[v * d.influences + s * 4 + k] = d.weights[(s * vertexCount + v) * 4 + k];
          }
      d.joints = std::move(joints);
      d.weights = std::move(weights);
    }
  }

  // A primitive's vertices and indices, from its accessors or its Draco-compressed data. Attributes
  // other than POSITION are empty when absent; every present one has one element per position.
  PrimitiveData readPrimitive(const tinygltf::Primitive& prim, const std::string& where) const {
    if (prim.attributes.find("POSITION") == prim.attributes.end()) fail(where + " has no POSITION attribute");
    if (auto draco = prim.extensions.find("KHR_draco_mesh_compression"); draco != prim.extensions.end())
      return readDracoPrimitive(prim, draco->second, where);
    PrimitiveData d;
    d.positions = readVec<Vec3, 3>(prim.attributes.at("POSITION"), where + " POSITION", quantized_);
    const size_t vertexCount = d.positions.size();
    auto sameCount = [&](size_t n, const char* name) {
      if (n != vertexCount) fail(where + ": " + name + " count differs from POSITION count");
    };
    if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
      d.normals = readVec<Vec3, 3>(it->second, where + " NORMAL");
      sameCount(d.normals.size(), "NORMAL");
    }
    if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
      d.uvs = readVec<Vec2, 2>(it->second, where + " TEXCOORD_0", quantized_);
      sameCount(d.uvs.size(), "TEXCOORD_0");
    }
    if (auto it = prim.attributes.find("TANGENT"); it != prim.attributes.end()) {
      if (accessor(it->second, where + " TANGENT").type != TINYGLTF_TYPE_VEC4) fail(where + " TANGENT: expected a VEC4 accessor");
      d.tangents = toTangents(readFloats(it->second, where + " TANGENT", 4));
      sameCount(d.tangents.size(), "TANGENT");
    }
    if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
      d.colors = readColors(it->second, where + " COLOR_0");
      sameCount(d.colors.size(), "COLOR_0");
    }
    readMotion(prim, where, d);
    if (prim.indices >= 0) {
      d.indices = readIndices(prim.indices, where);
    } else {
      d.indices.resize(vertexCount);
      for (size_t i = 0; i < vertexCount; ++i) d.indices[i] = uint32_t(i);
    }
    return d;
  }

  // KHR_draco_mesh_compression: the attributes the extension names come from the Draco data (the
  // accessors only describe them); the others would come from accessors, which Draco files do not mix.
  PrimitiveData readDracoPrimitive(const tinygltf::Primitive& prim, const tinygltf::Value& ext, const std::string& where) const {
    const std::string what = where + " (KHR_draco_mesh_compression)";
    if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsInt() || !ext.Has("attributes") ||
        !ext.Get("attributes").IsObject())
      fail(what + ": needs a bufferView and an attributes object");
    const int viewIndex = ext.Get("bufferView").GetNumberAsInt();
    if (viewIndex < 0 || size_t(viewIndex) >= model_.bufferViews.size()) fail(what + ": buffer view " + std::to_string(viewIndex) + " does not exist");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(viewIndex)];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      fail(what + ": buffer view " + std::to_string(viewIndex) + " refers to missing buffer " + std::to_string(view.buffer));
    const tinygltf::Buffer& buffer = model_.buffers[size_t(view.buffer)];
    if (!rangeFits(view.byteOffset, view.byteLength, buffer.data.size()))
      fail(what + ": buffer view " + std::to_string(viewIndex) + " runs past the end of its buffer");
    std::map<std::string, int> ids;
    std::map<std::string, bool> normalized;
    const tinygltf::Value& attributes = ext.Get("attributes");
    for (const std::string& name : attributes.Keys()) {
      if (!attributes.Get(name).IsInt()) fail(what + ": attribute " + name + " has no integer id");
      if (prim.attributes.find(name) == prim.attributes.end()) continue;  // not one the primitive declares
      ids[name] = attributes.Get(name).GetNumberAsInt();
      normalized[name] = accessor(prim.attributes.at(name), where + " " + name).normalized;
    }
    if (ids.find("POSITION") == ids.end()) fail(what + ": POSITION is not in the compressed data");
    DecodedMesh mesh;
    {
      const DecodeContext context(file_ + ": " + what + ": ");
      mesh = decodeDracoMesh({buffer.data.data() + view.byteOffset, view.byteLength}, ids, normalized, dracoBudget_);
    }
    PrimitiveData d;
    // Point i of a decoded attribute with at least `minComponents` components (nullptr: absent).
    auto attribute = [&](const char* name, int minComponents) -> const DecodedAttribute* {
      auto it = mesh.attributes.find(name);
      if (it == mesh.attributes.end()) return nullptr;
      if (it->second.components < minComponents)
        fail(what + ": " + name + " has " + std::to_string(it->second.components) + " components");
      return &it->second;
    };
    auto at = [](const DecodedAttribute& a, size_t i) { return &a.values[i * size_t(a.components)]; };
    const DecodedAttribute& position = *attribute("POSITION", 3);
    for (size_t i = 0; i < mesh.points; ++i) d.positions.push_back({at(position, i)[0], at(position, i)[1], at(position, i)[2]});
    if (const DecodedAttribute* n = attribute("NORMAL", 3))
      for (size_t i = 0; i < mesh.points; ++i) d.normals.push_back({at(*n, i)[0], at(*n, i)[1], at(*n, i)[2]});
    if (const DecodedAttribute* t = attribute("TEXCOORD_0", 2))
      for (size_t i = 0; i < mesh.points; ++i) d.uvs.push_back({at(*t, i)[0], at(*t, i)[1]});
    if (const DecodedAttribute* t = attribute("TANGENT", 4)) d.tangents = toTangents(t->values);  // exactly 4 (decodeDracoMesh)
    if (const DecodedAttribute* c = attribute("COLOR_0", 3))
      for (size_t i = 0; i < mesh.points; ++i) {
        const float* v = at(*c, i);
        d.colors.push_back({v[0], v[1], v[2], c->components == 4 ? v[3] : 1.0f});
      }
    d.indices = std::move(mesh.indices);
    return d;
  }

  // VEC4 floats as tangents, the bitangent sign snapped to +-1.
  static std::vector<Vec4> toTangents(const std::vector<float>& f) {
    std::vector<Vec4> out;
    for (size_t i = 0; i + 3 < f.size(); i += 4) out.push_back({f[i], f[i + 1], f[i + 2], f[i + 3] < 0 ? -1.0f : 1.0f});
    return out;
  }

  // The bytes of an accessor, validated: returns a pointer to element 0 and the stride.
  const unsigned char* accessorData(int accessorIndex, const std::string& what, size_t elementSize, size_t* stride,
                                    size_t* count) const {
    if (accessorIndex < 0 || size_t(accessorIndex) >= model_.accessors.size())
      fail(what + ": accessor " + std::to_string(accessorIndex) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[accessorIndex];
    if (a.sparse.isSparse) fail(what + ": sparse accessors are not supported");
    if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size())
      fail(what + ": accessor " + std::to_string(accessorIndex) + " has no valid buffer view");
    const tinygltf::BufferView& view = model_.bufferViews[a.bufferView];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      fail(what + ": buffer view " + std::to_string(a.bufferView) + " refers to missing buffer " + std::to_string(view.buffer));
    const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
    if (view.byteStride != 0 && view.byteStride < elementSize)
      fail(what + ": buffer view " + std::to_string(a.bufferView) + " has a byteStride of " + std::to_string(view.byteStride) +
           ", less than its " + std::to_string(elementSize) + "-byte elements");
    *stride = view.byteStride != 0 ? view.byteStride : elementSize;
    *count = a.count;
    if (!rangeFits(view.byteOffset, view.byteLength, buffer.data.size()))
      fail(what + ": buffer view " + std::to_string(a.bufferView) + " (offset " + std::to_string(view.byteOffset) + ", " +
           std::to_string(view.byteLength) + " bytes) runs past the end of buffer " + std::to_string(view.buffer) + " (" +
           std::to_string(buffer.data.size()) + " bytes; missing or truncated?)");
    // (count - 1) * stride + elementSize bytes from the accessor's offset, none of it allowed to wrap.
    std::optional<size_t> needed = a.count == 0 ? 0 : checkedMul(a.count - 1, *stride);
    if (needed) needed = checkedAdd(*needed, elementSize);
    if (!needed || !rangeFits(a.byteOffset, *needed, view.byteLength))
      fail(what + ": accessor " + std::to_string(accessorIndex) + " (" + std::to_string(a.count) + " elements from offset " +
           std::to_string(a.byteOffset) + ") runs past the end of its buffer view (" + std::to_string(view.byteLength) + " bytes)");
    const size_t start = view.byteOffset + a.byteOffset;  // both checked above
    return buffer.data.data() + start;
  }

  // An accessor's `n` components per element as floats: normalized integers mapped to [0, 1] or
  // [-1, 1]; unnormalized ones as their values where `integerValues` allows them (POSITION and
  // TEXCOORD under KHR_mesh_quantization, whose node transforms dequantize them).
  std::vector<float> readFloats(int accessorIndex, const std::string& what, int n, bool integerValues = false) const {
    const tinygltf::Accessor& a = model_.accessors[size_t(accessorIndex)];
    size_t componentSize = 0;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: componentSize = 4; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: case TINYGLTF_COMPONENT_TYPE_SHORT: componentSize = 2; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: case TINYGLTF_COMPONENT_TYPE_BYTE: componentSize = 1; break;
      default: fail(what + ": unsupported component type " + std::to_string(a.componentType));
    }
    if (componentSize != 4 && !a.normalized && !integerValues)
      fail(what + ": integer components must be normalized" +
           std::string(quantized_ ? "" : " (unnormalized POSITION and TEXCOORD need KHR_mesh_quantization in extensionsUsed)"));
    const bool values = componentSize != 4 && !a.normalized;
    size_t stride = 0, count = 0;
    const unsigned char* data = accessorData(accessorIndex, what, componentSize * size_t(n), &stride, &count);
    std::vector<float> out(count * size_t(n));
    for (size_t i = 0; i < count; ++i) {
      for (int k = 0; k < n; ++k) {
        const unsigned char* p = data + i * stride + size_t(k) * componentSize;
        float& c = out[i * size_t(n) + size_t(k)];
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&c, p, 4); break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); c = values ? float(v) : v / 65535.0f; break; }
          case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); c = values ? float(v) : std::max(v / 32767.0f, -1.0f); break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: c = values ? float(*p) : *p / 255.0f; break;
          default: c = values ? float(int8_t(*p)) : std::max(int8_t(*p) / 127.0f, -1.0f); break;
        }
        if (!std::isfinite(c)) fail(what + ": element " + std::to_string(i) + " is not finite");
      }
    }
    return out;
  }

  const tinygltf::Accessor& accessor(int accessorIndex, const std::string& what) const {
    if (accessorIndex < 0 || size_t(accessorIndex) >= model_.accessors.size())
      fail(what + ": accessor " + std::to_string(accessorIndex) + " does not exist");
    return model_.accessors[size_t(accessorIndex)];
  }

  template <typename V, int N>
  std::vector<V> readVec(int accessorIndex, const std::string& what, bool integerValues = false) const {
    const int expectedType = N == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC2;
    if (accessor(accessorIndex, what).type != expectedType) fail(what + ": expected a VEC" + std::to_string(N) + " accessor");
    const std::vector<float> f = readFloats(accessorIndex, what, N, integerValues);
    std::vector<V> out(f.size() / N);
    for (size_t i = 0; i < out.size(); ++i) {
      if constexpr (N == 3) out[i] = V{f[3 * i], f[3 * i + 1], f[3 * i + 2]};
      else out[i] = V{f[2 * i], f[2 * i + 1]};
    }
    return out;
  }

  // COLOR_0: VEC3 or VEC4 (alpha 1 when absent), linear.
  std::vector<Vec4> readColors(int accessorIndex, const std::string& what) const {
    const int type = accessor(accessorIndex, what).type;
    if (type != TINYGLTF_TYPE_VEC3 && type != TINYGLTF_TYPE_VEC4) fail(what + ": expected a VEC3 or VEC4 accessor");
    const int n = type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
    const std::vector<float> f = readFloats(accessorIndex, what, n);
    std::vector<Vec4> out(f.size() / size_t(n));
    for (size_t i = 0; i < out.size(); ++i)
      out[i] = {f[i * n], f[i * n + 1], f[i * n + 2], n == 4 ? f[i * n + 3] : 1.0f};
    return out;
  }

  std::vector<uint32_t> readIndices(int accessorIndex, const std::string& where) const {
    const std::string what = where + " indices";
    if (accessorIndex < 0 || size_t(accessorIndex) >= model_.accessors.size())
      fail(what + ": accessor " + std::to_string(accessorIndex) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[accessorIndex];
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(what + ": expected a SCALAR accessor");
    size_t size = 0;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
      default: fail(what + ": component type " + std::to_string(a.componentType) + " is not an index type");
    }
    size_t stride = 0, count = 0;
    const unsigned char* data = accessorData(accessorIndex, what, size, &stride, &count);
    std::vector<uint32_t> out(count);
    for (size_t i = 0; i < count; ++i) {
      const unsigned char* p = data + i * stride;
      if (size == 4) std::memcpy(&out[i], p, 4);
      else if (size == 2) { uint16_t v; std::memcpy(&v, p, 2); out[i] = v; }
      else out[i] = *p;
    }
    return out;
  }

  static constexpr uint64_t kUncounted = ~uint64_t{0}, kVisiting = ~uint64_t{0} - 1;
  static constexpr int kMaxNodeDepth = 256;
  static constexpr size_t kMaxWarnings = 32;

  std::string file_;
  const tinygltf::Model& model_;
  Scene& scene_;
  const std::map<std::string, std::string>& unreadableFiles_;  // decoded URI -> why it could not be read
  LoadWarnings* warnings_;
  bool quantized_;  // KHR_mesh_quantization: POSITION and TEXCOORD may be unnormalized integers
  size_t warned_ = 0, suppressedWarnings_ = 0;
  int defaultMaterial_ = -1;
  std::vector<uint64_t> instancesUnder_;
  std::vector<Aabb> meshBounds_;
  std::map<int, int> gltfToMesh_;
  std::map<std::pair<int, bool>, int32_t> imageToTexture_;
  ImageBudget imageBudget_;
  // What the file's Draco primitives may still decode to (the readers of primitives are const).
  mutable uint64_t dracoBudget_ = kMaxDracoDecodeBytes;
  std::vector<uint8_t> cameraBelow_, lightBelow_;
  bool warnedLights_ = false;
  size_t lightVisits_ = 0;
  static constexpr size_t kMaxLightVisits = size_t{1} << 20;
  std::optional<Camera> camera_;  // (image, sRGB) -> texture
  uint32_t cameraNode_ = kNoNode;  // camera_'s node
  std::vector<std::vector<Vec3>> pendingNormals_;
  std::vector<std::vector<Vec2>> pendingUvs_;
  std::vector<std::vector<Vec4>> pendingColors_, pendingTangents_;
  std::vector<size_t> pendingCounts_;
  std::vector<MeshMotion> pendingMotion_;
  std::map<int, MeshMotion> meshMotion_;  // per mesh index: what deforms it
  std::vector<uint32_t> instanceNode_;    // per instance: SceneAnimation::instanceNode
  static constexpr size_t kMaxDeformedVertices = size_t{1} << 24;  // vertices and morph deltas of the copies
  static constexpr size_t kMaxMorphDeltas = size_t{1} << 24;       // read from the file's targets
  mutable size_t morphDeltas_ = 0;
  size_t deformedVertices_ = 0;
  bool warnedDeformBudget_ = false;
  std::vector<std::string> skippedPrimitives_;
};

// tinygltf hands every image to this callback as it parses; decoding waits until a texture needs the
// image (GltfReader::textureFor), after the meshopt views are decoded, so that it reads the buffers as
// they will be read, under the file's decode budget, with one decoded copy at a time. An image in a
// buffer view arrives as a pointer tinygltf never checked against its buffer: it is not touched here.
bool keepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                      int size, void*) {
  image->as_is = true;
  image->width = image->height = 0;
  if (image->bufferView < 0 && bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

// The JSON of a .gltf, or of a .glb's first chunk; empty when the header is malformed (tinygltf then
// reports it).
std::string_view gltfJson(std::span<const uint8_t> bytes, bool binary) {
  const auto* chars = reinterpret_cast<const char*>(bytes.data());
  if (!binary) return {chars, bytes.size()};
  if (bytes.size() < 20) return {};
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  if (length > bytes.size() - 20) return {};
  return {chars + 20, length};
}

// tinygltf hands an image stored in a buffer view to the image callback as &buffer.data[view.byteOffset]
// with view.byteLength bytes, checking neither against the buffer: a hostile offset points anywhere.
// Every such view is checked here, before tinygltf runs, against its buffer's byteLength as tinygltf
// will hold it (after prepareCompressedJson has shrunk meshopt fallback buffers to 4 bytes; tinygltf
// enforces byteLength on the data it loads). The callback never reads through that pointer: the
// bytes are taken again, checked, when the image is decoded.
void checkImageViews(const nlohmann::json& doc, const std::string& name) {
  if (!doc.is_object() || !doc.contains("images") || !doc["images"].is_array()) return;
  auto unsignedAt = [](const nlohmann::json& object, const char* key, uint64_t fallback) -> std::optional<uint64_t> {
    if (!object.is_object() || !object.contains(key)) return fallback;
    const nlohmann::json& v = object[key];
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_integer() && v.get<int64_t>() >= 0) return uint64_t(v.get<int64_t>());
    return std::nullopt;  // a float or a negative value: tinygltf rejects it
  };
  const nlohmann::json& views = doc.value("bufferViews", nlohmann::json::array());
  const nlohmann::json& buffers = doc.value("buffers", nlohmann::json::array());
  const nlohmann::json& images = doc["images"];
  for (size_t i = 0; i < images.size(); ++i) {
    const std::optional<uint64_t> v = unsignedAt(images[i], "bufferView", ~uint64_t{0});
    if (!v || *v == ~uint64_t{0} || !views.is_array() || *v >= views.size()) continue;  // tinygltf reports these
    const nlohmann::json& view = views[size_t(*v)];
    // A meshopt-compressed view's bytes are decoded into a buffer of their own; encodedBytes checks them.
    if (meshoptExtension(view) != nullptr) continue;
    const std::optional<uint64_t> buffer = unsignedAt(view, "buffer", ~uint64_t{0});
    if (!buffer || !buffers.is_array() || *buffer >= buffers.size()) continue;
    const std::optional<uint64_t> offset = unsignedAt(view, "byteOffset", 0), length = unsignedAt(view, "byteLength", 0);
    const std::optional<uint64_t> size = unsignedAt(buffers[size_t(*buffer)], "byteLength", 0);
    if (!offset || !length || !size) continue;
    if (*length > uint64_t(INT_MAX) || !rangeFits(*offset, *length, *size))
      throw SceneError(name + ": image " + std::to_string(i) + ": its buffer view " + std::to_string(*v) + " (offset " +
                       std::to_string(*offset) + ", " + std::to_string(*length) + " bytes) runs past the end of buffer " +
                       std::to_string(*buffer) + " (" + std::to_string(*size) + " bytes)");
  }
}

// glTF 1.0 (asset.version "1.0", meshes and nodes as objects, or a version-1 GLB) is a different format
// that tinygltf would report as a missing "asset" object or worse: say what it is.
void rejectGltf1(const nlohmann::json& doc, std::span<const uint8_t> bytes, bool binary, const std::string& name) {
  const char* advice = ": glTF 1.0 is not supported; rtwave reads glTF 2.0 (convert the file to glTF 2.0 first)";
  if (binary && bytes.size() >= 8) {
    uint32_t version = 0;
    std::memcpy(&version, bytes.data() + 4, 4);
    if (version == 1) throw SceneError(name + advice);
  }
  if (!doc.is_object()) return;
  if (doc.contains("asset") && doc["asset"].is_object() && doc["asset"].contains("version")) {
    const nlohmann::json& v = doc["asset"]["version"];
    if ((v.is_string() && v.get<std::string>().rfind("1.", 0) == 0) || (v.is_string() && v.get<std::string>() == "1") ||
        (v.is_number() && v.get<double>() < 2.0))
      throw SceneError(name + advice);
  }
  for (const char* key : {"meshes", "nodes", "accessors", "materials"})
    if (doc.contains(key) && doc[key].is_object()) throw SceneError(name + advice);  // 1.0 keeps these by id
}

// The glTF extensions rtwave reads. A file whose extensionsRequired names another cannot be shown as
// its author meant, so it is refused, as the glTF specification asks.
void rejectRequiredExtensions(const nlohmann::json& doc, const std::string& name) {
  static const std::set<std::string> kSupported = {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression",
                                                   "KHR_texture_transform", "KHR_lights_punctual", "KHR_mesh_quantization",
                                                   "KHR_materials_variants", "EXT_texture_webp"};
  if (!doc.is_object() || !doc.contains("extensionsRequired") || !doc["extensionsRequired"].is_array()) return;
  std::string missing;
  size_t count = 0;
  for (const nlohmann::json& e : doc["extensionsRequired"])
    if (e.is_string() && !kSupported.count(e.get<std::string>()) && !isSupportedMaterialExtension(e.get<std::string>())) {
      missing += (count++ == 0 ? "" : ", ") + e.get<std::string>().substr(0, 100);
      if (count == 8) break;
    }
  if (count > 0)
    throw SceneError(name + ": the file requires " + (count == 1 ? "the glTF extension " : "the glTF extensions ") + missing +
                     ", which rtwave does not implement (extensionsRequired: without it the file cannot be shown as meant)");
}

// A .gltf (or .glb, its BIN chunk kept) with `json` in place of its JSON.
std::vector<uint8_t> withJson(std::span<const uint8_t> bytes, bool binary, std::string json) {
  if (!binary) return {json.begin(), json.end()};
  while (json.size() % 4 != 0) json.push_back(' ');
  const std::string_view oldJson = gltfJson(bytes, binary);
  const size_t rest = 20 + oldJson.size();  // the chunks after JSON
  std::vector<uint8_t> out(20);
  auto put = [&](size_t at, uint32_t v) { std::memcpy(out.data() + at, &v, 4); };
  std::memcpy(out.data(), "glTF", 4);
  put(4, 2);
  put(12, uint32_t(json.size()));
  std::memcpy(out.data() + 16, "JSON", 4);
  out.insert(out.end(), json.begin(), json.end());
  if (rest <= bytes.size()) out.insert(out.end(), bytes.begin() + std::ptrdiff_t(rest), bytes.end());
  put(8, uint32_t(std::min<size_t>(out.size(), UINT32_MAX)));
  return out;
}

// A glTF's external files: URIs resolve against the glTF file's folder only, never the current
// directory (where tinygltf looks next), and never through shell expansion (tinygltf's default
// ExpandFilePath). Each failure's reason is kept for the message of whatever needed the file.
struct ExternalFiles {
  std::string prefix;                  // the folder as tinygltf joins it to a URI ("dir/"); empty: none
  ExternalFileReader read = nullptr;   // nullptr: the glTF came as bytes
  std::map<std::string, std::string> unreadable;  // decoded URI -> why it could not be read
};

tinygltf::FsCallbacks externalFileAccess(ExternalFiles& files) {
  tinygltf::FsCallbacks fs{};
  // "Exists" for the folder's candidate alone, so that tinygltf asks ReadWholeFile, whose reason
  // (no such file, a directory, given as bytes) reaches the message.
  fs.FileExists = [](const std::string& path, void* user) {
    const auto& f = *static_cast<const ExternalFiles*>(user);
    return path.compare(0, f.prefix.size(), f.prefix) == 0;
  };
  fs.ExpandFilePath = [](const std::string& path, void*) { return path; };
  fs.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto& f = *static_cast<ExternalFiles*>(user);
    std::string why;
    const bool ok = f.read != nullptr ? f.read(path, *out, why) : (why = "cannot be read: the glTF was given as bytes", false);
    if (ok) return true;
    f.unreadable[path.substr(f.prefix.size())] = why;
    if (err != nullptr) *err += "external file \"" + path + "\" " + why;
    return false;
  };
  fs.WriteWholeFile = [](std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; };
  fs.user_data = &files;
  return fs;
}

}  // namespace

namespace {

// Why `text` is not JSON, in nlohmann's words (as tinygltf reports it natively), found without
// exceptions: the browser build cannot catch them.
std::string jsonSyntaxError(std::string_view text) {
  struct Syntax : nlohmann::json::json_sax_t {
    std::string error;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& e) override {
      at = position;
      last = token;
      id = e.id;
      error = e.what();
      return false;
    }
    size_t at = 0;
    std::string last;
    int id = 0;
  } syntax;
  nlohmann::json::sax_parse(text, &syntax);
  if (syntax.error.empty()) return {};
  // nlohmann's message without its "[json.exception.parse_error.101] " tag; a number too large for
  // a double gets its place, which nlohmann's message lacks.
  const size_t tag = syntax.error.find("] ");
  std::string why = tag == std::string::npos ? syntax.error : syntax.error.substr(tag + 2);
  if (syntax.id == 406) {
    const size_t upTo = std::min(syntax.at, text.size());
    const size_t line = size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(upTo), '\n')) + 1;
    const size_t lineStart = upTo == 0 ? std::string_view::npos : text.rfind('\n', upTo - 1);
    const size_t column = upTo - (lineStart == std::string_view::npos ? 0 : lineStart + 1) - std::min(syntax.last.size(), upTo);
    why = "line " + std::to_string(line) + ", column " + std::to_string(column + 1) + ": the number " + syntax.last.substr(0, 40) +
          " is too large (JSON numbers here must fit a double)";
  }
  return why;
}

// A glTF camera has a direction but no target: its target goes on the view axis at the depth of the
// middle of the scene's bounds, so that a thin lens (whose focus defaults to the target's distance)
// focuses on the scene, not 1 unit ahead. 1 when the scene is behind the camera or has no extent.
float viewDepth(const Scene& scene) {
  const Aabb bounds = scene.worldBounds();
  const Vec3 forward = normalize(scene.camera.target - scene.camera.eye);
  const float depth = dot((bounds.lo + bounds.hi) * 0.5f - scene.camera.eye, forward);
  return std::isfinite(depth) && depth > 1e-6f ? depth : 1.0f;
}

}  // namespace

// tinygltf takes data URIs of the image types it knew (PNG, JPEG, BMP, GIF) only: an embedded WebP
// (EXT_texture_webp) or KTX2 image is relabelled as plain bytes, which the decoder tells apart by
// their contents. Returns whether anything changed.
bool relabelImageDataUris(nlohmann::json& doc) {
  if (!doc.is_object() || !doc.contains("images") || !doc["images"].is_array()) return false;
  bool changed = false;
  for (nlohmann::json& image : doc["images"]) {
    if (!image.is_object() || !image.contains("uri") || !image["uri"].is_string()) continue;
    const std::string& uri = image["uri"].get_ref<const std::string&>();
    for (const char* type : {"data:image/webp;base64,", "data:image/ktx2;base64,"})
      if (uri.rfind(type, 0) == 0) {
        std::string relabelled = "data:application/octet-stream;base64," + uri.substr(std::strlen(type));
        image["uri"] = std::move(relabelled);  // `uri` refers to the old string: not read again
        changed = true;
        break;
      }
  }
  return changed;
}

Scene parseGltf(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                ExternalFileReader readFile, LoadWarnings* warnings) {
  if (bytes.size() > UINT_MAX) throw SceneError(name + ": larger than 4 GiB, the most tinygltf reads");
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  nlohmann::json doc = nlohmann::json::parse(gltfJson(bytes, binary), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded())
    if (const std::string error = jsonSyntaxError(gltfJson(bytes, binary)); !error.empty()) throw SceneError(name + ": " + error);
  rejectGltf1(doc, bytes, binary, name);
  rejectRequiredExtensions(doc, name);
  std::vector<uint8_t> rewritten;  // the file as tinygltf can read it, when it is compressed
  const bool compressed = prepareCompressedJson(doc);
  if (relabelImageDataUris(doc) || compressed) {
    rewritten = withJson(bytes, binary, doc.dump());
    bytes = rewritten;
  }
  checkImageViews(doc, name);  // on the buffers as tinygltf will hold them (meshopt fallbacks replaced)
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  loader.SetImageLoader(keepEncodedImage, nullptr);
  ExternalFiles files;
  if (readFile != nullptr) {
    files.prefix = baseDir.empty() ? "./" : (baseDir.back() == '/' ? baseDir : baseDir + "/");
    files.read = readFile;
  }
  loader.SetFsCallbacks(externalFileAccess(files));
  std::string err, warn;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), baseDir)
                : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                             unsigned(bytes.size()), baseDir);
  } catch (const std::exception& e) {
    throw SceneError(name + ": malformed glTF (" + e.what() + ")");
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    throw SceneError(name + ": " + (err.empty() ? "not a valid glTF file" : err));
  }
  if (warnings != nullptr && !warn.empty()) warnings->messages.push_back(name + ": " + warn);
  {
    const DecodeContext context(name + ": ");
    decodeMeshoptBufferViews(model, kMaxDecodedViewBytes);
  }
  Scene scene;
  scene.name = std::filesystem::path(name).stem().string();
  GltfReader reader(name, model, scene, files.unreadable, warnings);
  reader.read();
  poseScene(scene, 0.0);  // SPEC §9: without --time a scene is at time 0, its weights applied
  refuseOutOfRangeCoordinates(scene, name);
  scene.camera = reader.camera().value_or(defaultCameraFor(scene));
  if (reader.camera()) scene.camera.target = scene.camera.eye + normalize(scene.camera.target - scene.camera.eye) * viewDepth(scene);
  scene.cameraFramesBounds = !reader.camera().has_value();
  if (scene.animation.cameraNode != kNoNode)  // an animated camera, where it is at time 0
    scene.camera = cameraAtPose(scene.animation, evaluatePose(scene.animation, 0.0), scene.camera);
  return scene;
}


Scene loadGltfFromMemory(std::span<const uint8_t> bytes, const std::string& name, LoadWarnings* warnings) {
  return parseGltf(bytes, name, "", nullptr, warnings);
}

}  // namespace rtwave
