// Scenes that move (SPEC §9): glTF 2.0 animations, skins and morph targets, and the CPU evaluation of
// a pose that the GPU deformation (GpuScene::setPose) and the tests compare with.
//
// Time is in seconds on one clock for all of a file's animations; before an animation's first key and
// after its last its channels hold their end values. A pose is evaluated as glTF 2.0 says:
//   node world = parent world x local (T x R x S, or the node's matrix, which channels cannot target);
//   morphed = rest + sum_i weight_i x delta_i (POSITION, NORMAL, TANGENT; normals and tangents renormalized);
//   skinned = sum_k w_k x (world[joint_k] x inverseBind_k) x morphed, in world space: the skinned
//   mesh's node transform does not apply (its instance is the identity).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rtwave/camera.h"
#include "rtwave/math.h"

namespace rtwave {

struct Scene;
struct Instance;

inline constexpr uint32_t kNoNode = 0xFFFFFFFFu;

// A node's local transform as glTF holds it: translation, rotation (a unit quaternion x, y, z, w)
// and scale, or a matrix (which animations do not target).
struct NodeTransform {
  Vec3 translation{0, 0, 0};
  Vec4 rotation{0, 0, 0, 1};
  Vec3 scale{1, 1, 1};
  bool hasMatrix = false;
  Mat3x4 matrix;
  [[nodiscard]] Mat3x4 toMatrix() const;
};

struct AnimationNode {
  uint32_t parent = kNoNode;
  NodeTransform local;
  std::vector<float> weights;  // morph weights: node.weights, else its mesh's mesh.weights
};

enum class Interpolation : uint32_t { Step, Linear, CubicSpline };
enum class AnimationPath : uint32_t { Translation, Rotation, Scale, Weights };

// Keyframes: `times` strictly increasing; `values` holds `width` floats per key (3 for translation
// and scale, 4 for rotation, the morph target count for weights), three times over for CUBICSPLINE
// (in-tangent, value, out-tangent per key).
struct AnimationSampler {
  Interpolation interpolation = Interpolation::Linear;
  std::vector<float> times;
  std::vector<float> values;
  uint32_t width = 0;
  // The value at `time` (width floats), clamped at the ends; rotations slerped along the shorter
  // arc (LINEAR) and normalized (every mode).
  [[nodiscard]] std::vector<float> sample(double time, bool rotation) const;
};

struct AnimationChannel {
  uint32_t sampler = 0;
  uint32_t node = 0;
  AnimationPath path = AnimationPath::Translation;
};

struct Animation {
  std::string name;
  std::vector<AnimationSampler> samplers;
  std::vector<AnimationChannel> channels;
  float start = 0, end = 0;  // the first and last key times over its samplers
};

struct Skin {
  std::string name;
  std::vector<uint32_t> joints;           // nodes
  std::vector<Mat3x4> inverseBindMatrices; // one per joint (identity when the file has none)
};

// A mesh whose vertices move: its rest attributes, morph targets and skin influences. The loader gives
// such a mesh one instance (a glTF mesh used by several deforming nodes is copied per node); instances
// sharing one (atrium:N's copies) all show it deformed alike.
struct MeshDeformation {
  uint32_t mesh = 0;      // index into Scene::meshes, whose positions/normals/tangents hold the current pose
  uint32_t instance = 0;  // its one instance
  uint32_t node = 0;      // the node whose weights it takes
  uint32_t skin = kNoNode;
  std::vector<Vec3> restPositions, restNormals;  // normals empty when the mesh has none
  std::vector<Vec4> restTangents;                // empty when the mesh has none
  struct Target {
    std::vector<Vec3> positions, normals, tangents;  // deltas; each empty or one per vertex
  };
  std::vector<Target> targets;
  // Skinning: `influences` (joint, weight) pairs per vertex, 4 per JOINTS_n/WEIGHTS_n set; joint
  // indices into the skin's joints. Weights are divided by their sum; a vertex whose weights are all
  // zero follows the mesh node (joint index == joints.size()).
  uint32_t influences = 0;
  std::vector<uint32_t> joints;
  std::vector<float> weights;
};

// What moves in a scene, and what of it the loader could not play.
struct SceneAnimation {
  std::vector<AnimationNode> nodes;        // a glTF file's nodes (empty when nothing moves)
  std::vector<Animation> animations;
  std::vector<Skin> skins;
  std::vector<MeshDeformation> deformations;
  std::vector<uint32_t> instanceNode;      // per Scene instance, the node that places it (kNoNode: fixed)
  uint32_t cameraNode = kNoNode;           // the node of the scene's camera (Scene::camera), when it has one
  std::vector<std::string> unplayable;     // animated content left at rest, one line each
  int selected = -1;                       // the animation played (-1: all)

  [[nodiscard]] bool moves() const { return !animations.empty() || !deformations.empty(); }
  // Seconds until the last key of the animations played.
  [[nodiscard]] float duration() const;
  // Plays only animation `nameOrIndex` (a name, or an index into animations); "" plays all. Throws
  // rtwave::Error naming the animations there are.
  void select(const std::string& nameOrIndex);
};

// The evaluated state of the node graph at one time.
struct ScenePose {
  double time = 0;
  std::vector<Mat3x4> world;                 // per node
  std::vector<std::vector<float>> weights;   // per node, the morph weights
  // Per deformation: its joint matrices (world[joint] x inverseBind, then the mesh node's world for
  // weightless vertices); empty without a skin.
  std::vector<std::vector<Mat3x4>> jointMatrices;
};

ScenePose evaluatePose(const SceneAnimation& animation, double time);

// The scene's camera at `pose`: its node's world transform applied to the camera as it is at rest
// (`rest`, which that transform placed), looking down the node's -z with its +y up; `rest` when the
// camera has no node.
Camera cameraAtPose(const SceneAnimation& animation, const ScenePose& pose, const Camera& rest);

// Poses `scene` at `time` on the CPU: moved instances get their node's world transform, deforming
// meshes their morphed and skinned vertices (the reference the GPU deformation is checked against).
void poseScene(Scene& scene, double time);

// Gives `instance` the transform of its node at a pose; a node scaled to nothing (animations hide
// parts so) hides it (mask 0) under an invertible stand-in.
void placeAtPose(Instance& instance, const Mat3x4& world);

// The CPU deformation of one mesh (morph, then skin): its positions, normals and tangents under the
// morph `weights` and, when skinned, `jointMatrices` (ScenePose::jointMatrices).
void deformMesh(const MeshDeformation& d, const std::vector<float>& weights, const std::vector<Mat3x4>& jointMatrices,
                std::vector<Vec3>& positions, std::vector<Vec3>& normals, std::vector<Vec4>& tangents);

}  // namespace rtwave
