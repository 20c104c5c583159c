// glTF 2.0 animation: the node graph's local transforms and morph weights, animations (channels and
// samplers) and skins, into include/rtwave/animation.h's SceneAnimation. Deforming meshes are made
// by the loader as it places them (GltfReader::visitNode).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "rtwave/animation.h"

namespace tinygltf {
class Model;
class Node;
}  // namespace tinygltf

namespace rtwave {

// An accessor's `components` floats per element, validated (normalized integers mapped to [0, 1] or
// [-1, 1]); throws SceneError for a bad accessor.
using GltfFloatReader = std::function<std::vector<float>(int accessor, const std::string& what, int components)>;
using GltfWarn = std::function<void(const std::string&)>;

// A node's local transform as the file gives it (its matrix, or its TRS), in floats; not checked.
NodeTransform gltfNodeTransform(const tinygltf::Node& node);

// Nodes, animations and skins; nodes stay empty when the file has neither animations, skins nor
// morph targets. A channel or sampler that cannot be played is left out with a warning and a line in
// `unplayable`; a node graph that is not a forest (a node with two parents) plays nothing.
SceneAnimation readGltfAnimation(const tinygltf::Model& model, const GltfFloatReader& readFloats, const GltfWarn& warn);

}  // namespace rtwave
