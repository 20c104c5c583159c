// The small vector and affine-matrix types the scene, the acceleration structures and the CPU
// reference share. Plain aggregates of float, laid out like their WGSL counterparts.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rtwave {

struct Vec2 {
  float x = 0, y = 0;
};

struct Vec3 {
  float x = 0, y = 0, z = 0;
  constexpr float operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
  constexpr float& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
};

struct Vec4 {
  float x = 0, y = 0, z = 0, w = 0;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(float s, Vec3 a) { return a * s; }
constexpr Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr Vec3 operator/(Vec3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr bool operator==(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
constexpr float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(Vec3 a) { return a / length(a); }
inline bool isFinite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
constexpr Vec3 min(Vec3 a, Vec3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
constexpr Vec3 max(Vec3 a, Vec3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }

// An affine object-to-world transform: 3 rows of a 4x4 matrix whose last row is (0, 0, 0, 1).
// m[r][c]; column 3 is the translation. The same layout as a DXR/Vulkan instance transform.
struct Mat3x4 {
  float m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

  static Mat3x4 identity() { return {}; }
  static Mat3x4 translation(Vec3 t) {
    Mat3x4 r;
    r.m[0][3] = t.x;
    r.m[1][3] = t.y;
    r.m[2][3] = t.z;
    return r;
  }
  static Mat3x4 scale(Vec3 s) {
    Mat3x4 r;
    r.m[0][0] = s.x;
    r.m[1][1] = s.y;
    r.m[2][2] = s.z;
    return r;
  }
  // Rotation of `radians` about the unit axis `axis` (right-handed).
  static Mat3x4 rotation(Vec3 axis, float radians);

  [[nodiscard]] Vec3 transformPoint(Vec3 p) const {
    return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
            m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
            m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
  }
  [[nodiscard]] Vec3 transformVector(Vec3 v) const {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
  }
  // The inverse, computed in double; the caller guarantees the matrix is invertible.
  [[nodiscard]] Mat3x4 inverse() const;
  // Determinant of the 3x3 part (0: singular).
  [[nodiscard]] double determinant() const;
  // Every element is finite (no NaN, no infinity).
  [[nodiscard]] bool finite() const {
    for (const auto& row : m)
      for (float v : row)
        if (!std::isfinite(v)) return false;
    return true;
  }
};

// this * other: apply `other` first.
Mat3x4 operator*(const Mat3x4& a, const Mat3x4& b);

// An axis-aligned box; empty() when min > max on any axis (the default).
struct Aabb {
  Vec3 lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
          std::numeric_limits<float>::infinity()};
  Vec3 hi{-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
          -std::numeric_limits<float>::infinity()};

  void grow(Vec3 p) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  void grow(const Aabb& b) {
    lo = min(lo, b.lo);
    hi = max(hi, b.hi);
  }
  [[nodiscard]] bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  // Non-empty, with every coordinate and the centre finite: a box the acceleration structures can
  // quantise (lo + hi overflows for coordinates near the float range, so the centre is checked too).
  [[nodiscard]] bool finite() const { return !empty() && isFinite(lo) && isFinite(hi) && isFinite(center()); }
  [[nodiscard]] Vec3 center() const { return (lo + hi) * 0.5f; }
  [[nodiscard]] Vec3 extent() const { return hi - lo; }
  [[nodiscard]] float area() const {
    if (empty()) return 0.0f;
    const Vec3 e = extent();
    return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
  [[nodiscard]] bool contains(const Aabb& b) const {
    return b.lo.x >= lo.x && b.lo.y >= lo.y && b.lo.z >= lo.z && b.hi.x <= hi.x && b.hi.y <= hi.y &&
           b.hi.z <= hi.z;
  }
};

// World bounds of `box` under `xf`: per row, the translation plus the smaller / larger of each
// column's two products (Arvo). The GPU TLAS build computes the same expression in the same order.
Aabb transformAabb(const Mat3x4& xf, const Aabb& box);

// `box` grown outwards by max(|x| * 2^-20, 2^-100) on every face. Acceleration structures store
// padded bounds so that geometry never lies on a box face: a ray with a zero direction component
// whose origin lies exactly on a face would otherwise get a zero-width slab and miss the box.
// The product is exact and the subtraction rounds once, so the GPU computes the same bits.
inline float padLow(float x) { return x - std::max(std::abs(x) * 0x1p-20f, 0x1p-100f); }
inline float padHigh(float x) { return x + std::max(std::abs(x) * 0x1p-20f, 0x1p-100f); }
inline Aabb padBounds(const Aabb& box) {
  if (box.empty()) return box;
  return {{padLow(box.lo.x), padLow(box.lo.y), padLow(box.lo.z)}, {padHigh(box.hi.x), padHigh(box.hi.y), padHigh(box.hi.z)}};
}

}  // namespace rtwave
