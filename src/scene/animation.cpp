#include "rtwave/animation.h"

#include <algorithm>
#include <cmath>

#include "rtwave/error.h"
#include "rtwave/scene.h"

namespace rtwave {

namespace {

Mat3x4 quaternionMatrix(Vec4 q) {
  const double n = std::sqrt(double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z + double(q.w) * q.w);
  Mat3x4 r;
  if (!(n > 0) || !std::isfinite(n)) return r;
  const double x = q.x / n, y = q.y / n, z = q.z / n, w = q.w / n;
  r.m[0][0] = float(1 - 2 * (y * y + z * z));
  r.m[0][1] = float(2 * (x * y - z * w));
  r.m[0][2] = float(2 * (x * z + y * w));
  r.m[1][0] = float(2 * (x * y + z * w));
  r.m[1][1] = float(1 - 2 * (x * x + z * z));
  r.m[1][2] = float(2 * (y * z - x * w));
  r.m[2][0] = float(2 * (x * z - y * w));
  r.m[2][1] = float(2 * (y * z + x * w));
  r.m[2][2] = float(1 - 2 * (x * x + y * y));
  return r;
}

void normalize4(float* q) {
  const double n = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
  if (!(n > 0) || !std::isfinite(n)) {
    q[0] = q[1] = q[2] = 0, q[3] = 1;
    return;
  }
  for (int i = 0; i < 4; ++i) q[i] = float(q[i] / n);
}

// The cofactor matrix of the 3x3 part: normals transform by it (the inverse transpose up to a
// positive factor for positive determinants, the determinant's sign otherwise, kept so that a
// mirroring joint flips normals as it flips the winding).
Mat3x4 normalMatrix(const Mat3x4& a) {
  Mat3x4 c;
  const auto& m = a.m;
  c.m[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  c.m[0][1] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  c.m[0][2] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  c.m[1][0] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
  c.m[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
  c.m[1][2] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
  c.m[2][0] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
  c.m[2][1] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
  c.m[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
  for (auto& row : c.m) row[3] = 0;
  return c;
}

Vec3 safeNormalize(Vec3 v, Vec3 fallback) {
  const float l = length(v);
  return l > 0 && std::isfinite(l) ? v / l : fallback;
}

}  // namespace

Mat3x4 NodeTransform::toMatrix() const {
  if (hasMatrix) return matrix;
  return Mat3x4::translation(translation) * quaternionMatrix(rotation) * Mat3x4::scale(scale);
}

std::vector<float> AnimationSampler::sample(double time, bool rotation) const {
  const size_t keys = times.size(), w = width;
  std::vector<float> out(w, 0.0f);
  if (keys == 0 || w == 0) return out;
  const bool cubic = interpolation == Interpolation::CubicSpline;
  // Element `part` (0 in-tangent, 1 value, 2 out-tangent for CUBICSPLINE) of key k.
  const auto at = [&](size_t k, size_t part) { return &values[(cubic ? 3 * k + part : k) * w]; };
  const auto copyValue = [&](size_t k) {
    std::copy_n(at(k, cubic ? 1 : 0), w, out.begin());
    if (rotation) normalize4(out.data());
    return out;
  };
  if (!(time > times.front())) return copyValue(0);
  if (time >= times.back()) return copyValue(keys - 1);
  const size_t k = size_t(std::upper_bound(times.begin(), times.end(), float(time)) - times.begin()) - 1;
  if (k + 1 >= keys) return copyValue(keys - 1);
  const double t0 = times[k], t1 = times[k + 1], td = t1 - t0;
  const double s = std::clamp((time - t0) / td, 0.0, 1.0);
  switch (interpolation) {
    case Interpolation::Step:
      return copyValue(k);
    case Interpolation::Linear: {
      const float* a = at(k, 0);
      const float* b = at(k + 1, 0);
      if (rotation && w == 4) {
        double d = 0;
        for (int i = 0; i < 4; ++i) d += double(a[i]) * b[i];
        const double sign = d < 0 ? -1.0 : 1.0;  // the shorter arc
        d = std::abs(d);
        double wa = 1 - s, wb = s;
        if (d < 0.9995) {
          const double theta = std::acos(std::min(d, 1.0)), sinTheta = std::sin(theta);
          wa = std::sin((1 - s) * theta) / sinTheta;
          wb = std::sin(s * theta) / sinTheta;
        }
        for (int i = 0; i < 4; ++i) out[i] = float(wa * a[i] + wb * sign * b[i]);
        normalize4(out.data());
        return out;
      }
      for (size_t i = 0; i < w; ++i) out[i] = float(a[i] + s * (double(b[i]) - a[i]));
      return out;
    }
    case Interpolation::CubicSpline: {
      // glTF 2.0 Appendix C: Hermite with the tangents scaled by the key interval.
      const double s2 = s * s, s3 = s2 * s;
      const double hv0 = 2 * s3 - 3 * s2 + 1, hb0 = s3 - 2 * s2 + s, hv1 = -2 * s3 + 3 * s2, ha1 = s3 - s2;
      const float* v0 = at(k, 1);
      const float* b0 = at(k, 2);
      const float* v1 = at(k + 1, 1);
      const float* a1 = at(k + 1, 0);
      for (size_t i = 0; i < w; ++i) out[i] = float(hv0 * v0[i] + td * hb0 * b0[i] + hv1 * v1[i] + td * ha1 * a1[i]);
      if (rotation) normalize4(out.data());
      return out;
    }
  }
  return out;
}

void placeAtPose(Instance& instance, const Mat3x4& world) {
  const bool visible = world.finite() && std::abs(world.determinant()) > 1e-30 && world.inverse().finite();
  instance.mask = visible ? 0xFF : 0;
  instance.objectToWorld = visible ? world : Mat3x4::translation({world.m[0][3], world.m[1][3], world.m[2][3]});
  if (!instance.objectToWorld.finite()) instance.objectToWorld = Mat3x4::identity();
}

float SceneAnimation::duration() const {
  float end = 0;
  for (size_t a = 0; a < animations.size(); ++a)
    if (selected < 0 || size_t(selected) == a) end = std::max(end, animations[a].end);
  return end;
}

void SceneAnimation::select(const std::string& nameOrIndex) {
  if (nameOrIndex.empty()) {
    selected = -1;
    return;
  }
  for (size_t a = 0; a < animations.size(); ++a)
    if (animations[a].name == nameOrIndex) {
      selected = int(a);
      return;
    }
  if (std::all_of(nameOrIndex.begin(), nameOrIndex.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
      nameOrIndex.size() < 10 && std::stoul(nameOrIndex) < animations.size()) {
    selected = int(std::stoul(nameOrIndex));
    return;
  }
  std::string names;
  for (size_t a = 0; a < animations.size(); ++a)
    names += (a ? ", " : "") + std::to_string(a) + (animations[a].name.empty() ? "" : " \"" + animations[a].name + "\"");
  throw Error("no animation \"" + nameOrIndex + "\"; " +
              (animations.empty() ? std::string("the scene has none") : "the scene has " + names));
}

ScenePose evaluatePose(const SceneAnimation& animation, double time) {
  ScenePose pose;
  pose.time = time;
  const size_t n = animation.nodes.size();
  std::vector<NodeTransform> local(n);
  pose.weights.resize(n);
  for (size_t i = 0; i < n; ++i) {
    local[i] = animation.nodes[i].local;
    pose.weights[i] = animation.nodes[i].weights;
  }
  for (size_t a = 0; a < animation.animations.size(); ++a) {
    if (animation.selected >= 0 && size_t(animation.selected) != a) continue;
    const Animation& anim = animation.animations[a];
    for (const AnimationChannel& ch : anim.channels) {
      if (ch.node >= n || ch.sampler >= anim.samplers.size()) continue;
      const std::vector<float> v = anim.samplers[ch.sampler].sample(time, ch.path == AnimationPath::Rotation);
      NodeTransform& t = local[ch.node];
      switch (ch.path) {
        case AnimationPath::Translation: t.translation = {v[0], v[1], v[2]}; break;
        case AnimationPath::Rotation: t.rotation = {v[0], v[1], v[2], v[3]}; break;
        case AnimationPath::Scale: t.scale = {v[0], v[1], v[2]}; break;
        case AnimationPath::Weights: {
          std::vector<float>& w = pose.weights[ch.node];
          w.resize(std::max(w.size(), v.size()), 0.0f);
          std::copy(v.begin(), v.end(), w.begin());
          break;
        }
      }
    }
  }
  // Parents before children is not promised by the file: each node is resolved through its parent
  // chain, memoised (the loader refuses cycles and nodes with two parents).
  pose.world.assign(n, Mat3x4::identity());
  std::vector<uint8_t> done(n, 0);
  std::vector<uint32_t> chain;
  for (size_t i = 0; i < n; ++i) {
    chain.clear();
    for (uint32_t k = uint32_t(i); k != kNoNode && !done[k] && chain.size() <= n; k = animation.nodes[k].parent) chain.push_back(k);
    for (size_t c = chain.size(); c-- > 0;) {
      const uint32_t k = chain[c];
      const uint32_t p = animation.nodes[k].parent;
      pose.world[k] = p == kNoNode ? local[k].toMatrix() : pose.world[p] * local[k].toMatrix();
      done[k] = 1;
    }
  }
  pose.jointMatrices.resize(animation.deformations.size());
  for (size_t d = 0; d < animation.deformations.size(); ++d) {
    const MeshDeformation& def = animation.deformations[d];
    if (def.skin == kNoNode || def.skin >= animation.skins.size()) continue;
    const Skin& skin = animation.skins[def.skin];
    std::vector<Mat3x4>& m = pose.jointMatrices[d];
    for (size_t j = 0; j < skin.joints.size(); ++j)
      m.push_back((skin.joints[j] < n ? pose.world[skin.joints[j]] : Mat3x4::identity()) * skin.inverseBindMatrices[j]);
    m.push_back(def.node < n ? pose.world[def.node] : Mat3x4::identity());
  }
  return pose;
}

void deformMesh(const MeshDeformation& d, const std::vector<float>& weights, const std::vector<Mat3x4>& jointMatrices,
                std::vector<Vec3>& positions, std::vector<Vec3>& normals, std::vector<Vec4>& tangents) {
  const size_t count = d.restPositions.size();
  const bool hasNormals = !d.restNormals.empty(), hasTangents = !d.restTangents.empty();
  const bool skinned = d.influences > 0 && !jointMatrices.empty();
  positions.resize(count);
  normals.resize(d.restNormals.size());
  tangents.resize(d.restTangents.size());
  for (size_t v = 0; v < count; ++v) {
    Vec3 p = d.restPositions[v];
    const Vec3 restNormal = hasNormals ? d.restNormals[v] : Vec3{};
    const Vec3 restTangent = hasTangents ? Vec3{d.restTangents[v].x, d.restTangents[v].y, d.restTangents[v].z} : Vec3{};
    Vec3 n = restNormal, t = restTangent;
    for (size_t k = 0; k < d.targets.size() && k < weights.size(); ++k) {
      const float w = weights[k];
      if (w == 0.0f) continue;
      const MeshDeformation::Target& target = d.targets[k];
      if (!target.positions.empty()) p = p + target.positions[v] * w;
      if (hasNormals && !target.normals.empty()) n = n + target.normals[v] * w;
      if (hasTangents && !target.tangents.empty()) t = t + target.tangents[v] * w;
    }
    if (skinned) {
      Mat3x4 m;
      for (auto& row : m.m) std::fill(std::begin(row), std::end(row), 0.0f);
      for (uint32_t k = 0; k < d.influences; ++k) {
        const float w = d.weights[v * d.influences + k];
        if (w == 0.0f) continue;
        const Mat3x4& j = jointMatrices[std::min<size_t>(d.joints[v * d.influences + k], jointMatrices.size() - 1)];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c) m.m[r][c] += w * j.m[r][c];
      }
      p = m.transformPoint(p);
      n = normalMatrix(m).transformVector(n);
      t = m.transformVector(t);
    }
    positions[v] = p;
    if (hasNormals) normals[v] = safeNormalize(n, restNormal);
    if (hasTangents) {
      const Vec3 unit = safeNormalize(t, restTangent);
      tangents[v] = {unit.x, unit.y, unit.z, d.restTangents[v].w};
    }
  }
}

Camera cameraAtPose(const SceneAnimation& animation, const ScenePose& pose, const Camera& rest) {
  if (animation.cameraNode >= pose.world.size()) return rest;
  const Mat3x4& world = pose.world[animation.cameraNode];
  Camera c = rest;
  c.eye = world.transformPoint({0, 0, 0});
  const Vec3 forward = world.transformVector({0, 0, -1}), up = world.transformVector({0, 1, 0});
  if (!isFinite(c.eye) || !(length(forward) > 0) || !(length(cross(forward, up)) > 0)) return rest;
  c.target = c.eye + normalize(forward) * length(rest.target - rest.eye);
  c.up = normalize(up);
  return c;
}

void poseScene(Scene& scene, double time) {
  SceneAnimation& anim = scene.animation;
  if (!anim.moves()) return;
  const ScenePose pose = evaluatePose(anim, time);
  for (size_t i = 0; i < scene.instances.size() && i < anim.instanceNode.size(); ++i)
    if (anim.instanceNode[i] != kNoNode && anim.instanceNode[i] < pose.world.size())
      placeAtPose(scene.instances[i], pose.world[anim.instanceNode[i]]);
  scene.camera = cameraAtPose(anim, pose, scene.camera);
  static const std::vector<float> kNoWeights;
  for (size_t d = 0; d < anim.deformations.size(); ++d) {
    const MeshDeformation& def = anim.deformations[d];
    Mesh& mesh = scene.meshes[def.mesh];
    deformMesh(def, def.node < pose.weights.size() ? pose.weights[def.node] : kNoWeights, pose.jointMatrices[d],
               mesh.positions, mesh.normals, mesh.tangents);
  }
}

}  // namespace rtwave
