#include "scene/gltf_animation.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>

namespace rtwave {

namespace {

// A glTF matrix (column-major 4x4) as a Mat3x4.
Mat3x4 fromColumnMajor(const float* m) {
  Mat3x4 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) out.m[r][c] = m[c * 4 + r];
  return out;
}

bool hasLightBelow(const tinygltf::Model& model, int node, std::vector<uint8_t>& seen) {
  if (node < 0 || size_t(node) >= model.nodes.size() || seen[size_t(node)]) return false;
  seen[size_t(node)] = 1;
  const tinygltf::Node& n = model.nodes[size_t(node)];
  if (n.extensions.count("KHR_lights_punctual")) return true;
  for (int child : n.children)
    if (hasLightBelow(model, child, seen)) return true;
  return false;
}

class AnimationReader {
 public:
  AnimationReader(const tinygltf::Model& model, const GltfFloatReader& floats, const GltfWarn& warn)
      : model_(model), floats_(floats), warn_(warn) {}

  SceneAnimation read() {
    bool morphs = false;
    for (const tinygltf::Mesh& mesh : model_.meshes)
      for (const tinygltf::Primitive& prim : mesh.primitives) morphs = morphs || !prim.targets.empty();
    if (model_.animations.empty() && model_.skins.empty() && !morphs) return out_;
    if (!readNodes()) return out_;
    for (size_t s = 0; s < model_.skins.size(); ++s) readSkin(s);
    for (size_t a = 0; a < model_.animations.size(); ++a) readAnimation(a);
    return std::move(out_);
  }

 private:
  void unplayable(const std::string& what) {
    warn_(what);
    out_.unplayable.push_back(what);
  }

  bool readNodes() {
    const size_t n = model_.nodes.size();
    out_.nodes.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& in = model_.nodes[i];
      AnimationNode& node = out_.nodes[i];
      node.local = gltfNodeTransform(in);
      const std::vector<double>* weights = &in.weights;
      if (weights->empty() && in.mesh >= 0 && size_t(in.mesh) < model_.meshes.size()) weights = &model_.meshes[size_t(in.mesh)].weights;
      for (double w : *weights) node.weights.push_back(std::isfinite(w) ? float(w) : 0.0f);
      for (int child : in.children) {
        if (child < 0 || size_t(child) >= n) continue;  // the loader reports it
        if (out_.nodes[size_t(child)].parent != kNoNode && out_.nodes[size_t(child)].parent != uint32_t(i)) {
          out_.nodes.clear();
          unplayable("node " + std::to_string(child) + " has two parents (glTF requires a tree): animations and skins are not played");
          return false;
        }
        out_.nodes[size_t(child)].parent = uint32_t(i);
      }
    }
    return true;
  }

  void readSkin(size_t index) {
    const tinygltf::Skin& in = model_.skins[index];
    Skin skin;
    skin.name = in.name.empty() ? "skin" + std::to_string(index) : in.name;
    const std::string where = "skin " + std::to_string(index);
    for (int j : in.joints) {
      if (j < 0 || size_t(j) >= model_.nodes.size()) {
        unplayable(where + " names joint node " + std::to_string(j) + ", which does not exist: its meshes stay at rest");
        out_.skins.push_back({});
        return;
      }
      skin.joints.push_back(uint32_t(j));
    }
    skin.inverseBindMatrices.assign(skin.joints.size(), Mat3x4::identity());
    if (in.inverseBindMatrices >= 0) {
      const std::string what = where + " inverseBindMatrices";
      if (size_t(in.inverseBindMatrices) >= model_.accessors.size() ||
          model_.accessors[size_t(in.inverseBindMatrices)].type != TINYGLTF_TYPE_MAT4) {
        unplayable(what + ": not a MAT4 accessor; its meshes stay at rest");
        out_.skins.push_back({});
        return;
      }
      const std::vector<float> m = floats_(in.inverseBindMatrices, what, 16);
      if (m.size() < 16 * skin.joints.size()) {
        unplayable(what + ": fewer matrices than joints; its meshes stay at rest");
        out_.skins.push_back({});
        return;
      }
      for (size_t j = 0; j < skin.joints.size(); ++j) skin.inverseBindMatrices[j] = fromColumnMajor(&m[16 * j]);
    }
    out_.skins.push_back(std::move(skin));
  }

  // The morph targets of the mesh node `node` places (0 without a mesh).
  size_t targetCount(int node) const {
    const int mesh = model_.nodes[size_t(node)].mesh;
    if (mesh < 0 || size_t(mesh) >= model_.meshes.size() || model_.meshes[size_t(mesh)].primitives.empty()) return 0;
    return model_.meshes[size_t(mesh)].primitives[0].targets.size();
  }

  void readAnimation(size_t index) {
    const tinygltf::Animation& in = model_.animations[index];
    Animation anim;
    anim.name = in.name;
    const std::string where = "animation " + std::to_string(index) + (in.name.empty() ? "" : " (\"" + in.name + "\")");
    std::vector<int> samplerOf(in.samplers.size(), -1);
    std::vector<uint8_t> seen(model_.nodes.size());
    bool first = true;
    for (size_t c = 0; c < in.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = in.channels[c];
      const std::string what = where + " channel " + std::to_string(c);
      if (ch.target_node < 0) continue;  // no node: targets an extension's object, ignored as the spec allows
      if (size_t(ch.target_node) >= model_.nodes.size()) {
        unplayable(what + " targets node " + std::to_string(ch.target_node) + ", which does not exist");
        continue;
      }
      AnimationPath path;
      size_t width;
      if (ch.target_path == "translation") path = AnimationPath::Translation, width = 3;
      else if (ch.target_path == "rotation") path = AnimationPath::Rotation, width = 4;
      else if (ch.target_path == "scale") path = AnimationPath::Scale, width = 3;
      else if (ch.target_path == "weights") path = AnimationPath::Weights, width = targetCount(ch.target_node);
      else {
        unplayable(what + " animates \"" + ch.target_path + "\", which rtwave does not play");
        continue;
      }
      if (path != AnimationPath::Weights && model_.nodes[size_t(ch.target_node)].matrix.size() == 16) {
        unplayable(what + " animates node " + std::to_string(ch.target_node) + ", which has a matrix (glTF forbids it)");
        continue;
      }
      if (width == 0) {
        unplayable(what + " animates the weights of node " + std::to_string(ch.target_node) + ", whose mesh has no morph targets");
        continue;
      }
      std::fill(seen.begin(), seen.end(), 0);
      if (path != AnimationPath::Weights && hasLightBelow(model_, ch.target_node, seen))
        unplayable(what + " moves a light (node " + std::to_string(ch.target_node) + " or below): lights stay where they are at rest");
      if (ch.sampler < 0 || size_t(ch.sampler) >= in.samplers.size()) {
        unplayable(what + " uses sampler " + std::to_string(ch.sampler) + ", which does not exist");
        continue;
      }
      if (samplerOf[size_t(ch.sampler)] < 0) {
        AnimationSampler s;
        if (!readSampler(in.samplers[size_t(ch.sampler)], uint32_t(width), path == AnimationPath::Weights, where + " sampler " + std::to_string(ch.sampler), s)) continue;
        anim.start = first ? s.times.front() : std::min(anim.start, s.times.front());
        anim.end = first ? s.times.back() : std::max(anim.end, s.times.back());
        first = false;
        samplerOf[size_t(ch.sampler)] = int(anim.samplers.size());
        anim.samplers.push_back(std::move(s));
      } else if (anim.samplers[size_t(samplerOf[size_t(ch.sampler)])].width != width) {
        unplayable(what + ": its sampler's values do not fit \"" + ch.target_path + "\"");
        continue;
      }
      anim.channels.push_back({uint32_t(samplerOf[size_t(ch.sampler)]), uint32_t(ch.target_node), path});
    }
    out_.animations.push_back(std::move(anim));
  }

  bool readSampler(const tinygltf::AnimationSampler& in, uint32_t width, bool weights, const std::string& what, AnimationSampler& out) {
    if (in.interpolation == "STEP") out.interpolation = Interpolation::Step;
    else if (in.interpolation == "CUBICSPLINE") out.interpolation = Interpolation::CubicSpline;
    else if (in.interpolation.empty() || in.interpolation == "LINEAR") out.interpolation = Interpolation::Linear;
    else {
      unplayable(what + " has the unknown interpolation \"" + in.interpolation + "\"");
      return false;
    }
    const auto scalarFloat = [&](int a) {
      return a >= 0 && size_t(a) < model_.accessors.size() && model_.accessors[size_t(a)].type == TINYGLTF_TYPE_SCALAR &&
             model_.accessors[size_t(a)].componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    };
    if (!scalarFloat(in.input)) {
      unplayable(what + ": its input is not a SCALAR float accessor");
      return false;
    }
    out.times = floats_(in.input, what + " input", 1);
    if (out.times.empty()) {
      unplayable(what + " has no keys");
      return false;
    }
    for (size_t k = 1; k < out.times.size(); ++k)
      if (!(out.times[k] > out.times[k - 1])) {
        unplayable(what + ": key times must increase (key " + std::to_string(k) + ")");
        return false;
      }
    if (in.output < 0 || size_t(in.output) >= model_.accessors.size()) {
      unplayable(what + ": output accessor " + std::to_string(in.output) + " does not exist");
      return false;
    }
    const tinygltf::Accessor& output = model_.accessors[size_t(in.output)];
    const int components = output.type == TINYGLTF_TYPE_SCALAR ? 1 : output.type == TINYGLTF_TYPE_VEC3 ? 3
                           : output.type == TINYGLTF_TYPE_VEC4 ? 4 : 0;
    if (weights ? components != 1 : uint32_t(components) != width) {
      unplayable(what + ": its output accessor's type does not fit the channel");
      return false;
    }
    out.values = floats_(in.output, what + " output", components);
    out.width = width;
    const size_t perKey = size_t(width) * (out.interpolation == Interpolation::CubicSpline ? 3 : 1);
    if (out.values.size() != out.times.size() * perKey) {
      unplayable(what + ": " + std::to_string(out.values.size()) + " output values for " + std::to_string(out.times.size()) +
                 " keys of " + std::to_string(perKey));
      return false;
    }
    return true;
  }

  const tinygltf::Model& model_;
  const GltfFloatReader& floats_;
  const GltfWarn& warn_;
  SceneAnimation out_;
};

}  // namespace

NodeTransform gltfNodeTransform(const tinygltf::Node& in) {
  NodeTransform t;
  if (in.matrix.size() == 16) {
    float m[16];
    for (int k = 0; k < 16; ++k) m[k] = float(in.matrix[size_t(k)]);
    t.hasMatrix = true;
    t.matrix = fromColumnMajor(m);
  }
  if (in.translation.size() == 3) t.translation = {float(in.translation[0]), float(in.translation[1]), float(in.translation[2])};
  if (in.rotation.size() == 4) t.rotation = {float(in.rotation[0]), float(in.rotation[1]), float(in.rotation[2]), float(in.rotation[3])};
  if (in.scale.size() == 3) t.scale = {float(in.scale[0]), float(in.scale[1]), float(in.scale[2])};
  return t;
}

SceneAnimation readGltfAnimation(const tinygltf::Model& model, const GltfFloatReader& readFloats, const GltfWarn& warn) {
  return AnimationReader(model, readFloats, warn).read();
}

}  // namespace rtwave
