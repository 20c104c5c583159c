#include "rtwave/math.h"

namespace rtwave {

Mat3x4 Mat3x4::rotation(Vec3 axis, float radians) {
  const double c = std::cos(double(radians)), s = std::sin(double(radians)), t = 1.0 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  Mat3x4 r;
  r.m[0][0] = float(t * x * x + c);
  r.m[0][1] = float(t * x * y - s * z);
  r.m[0][2] = float(t * x * z + s * y);
  r.m[1][0] = float(t * x * y + s * z);
  r.m[1][1] = float(t * y * y + c);
  r.m[1][2] = float(t * y * z - s * x);
  r.m[2][0] = float(t * x * z - s * y);
  r.m[2][1] = float(t * y * z + s * x);
  r.m[2][2] = float(t * z * z + c);
  return r;
}

double Mat3x4::determinant() const {
  const double a = m[0][0], b = m[0][1], c = m[0][2];
  const double d = m[1][0], e = m[1][1], f = m[1][2];
  const double g = m[2][0], h = m[2][1], i = m[2][2];
  return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
}

Mat3x4 Mat3x4::inverse() const {
  const double a = m[0][0], b = m[0][1], c = m[0][2];
  const double d = m[1][0], e = m[1][1], f = m[1][2];
  const double g = m[2][0], h = m[2][1], i = m[2][2];
  const double invDet = 1.0 / determinant();
  double r[3][3] = {{(e * i - f * h) * invDet, (c * h - b * i) * invDet, (b * f - c * e) * invDet},
                    {(f * g - d * i) * invDet, (a * i - c * g) * invDet, (c * d - a * f) * invDet},
                    {(d * h - e * g) * invDet, (b * g - a * h) * invDet, (a * e - b * d) * invDet}};
  Mat3x4 out;
  for (int row = 0; row < 3; ++row) {
    double t = 0;
    for (int k = 0; k < 3; ++k) {
      out.m[row][k] = float(r[row][k]);
      t -= r[row][k] * double(m[k][3]);
    }
    out.m[row][3] = float(t);
  }
  return out;
}

Mat3x4 operator*(const Mat3x4& a, const Mat3x4& b) {
  Mat3x4 out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      double v = c == 3 ? double(a.m[r][3]) : 0.0;
      for (int k = 0; k < 3; ++k) v += double(a.m[r][k]) * double(b.m[k][c]);
      out.m[r][c] = float(v);
    }
  }
  return out;
}

Aabb transformAabb(const Mat3x4& xf, const Aabb& box) {
  if (box.empty()) return box;
  Aabb out;
  for (int r = 0; r < 3; ++r) {
    float lo = xf.m[r][3], hi = xf.m[r][3];
    for (int c = 0; c < 3; ++c) {
      const float p = xf.m[r][c] * box.lo[c], q = xf.m[r][c] * box.hi[c];
      lo += std::min(p, q);
      hi += std::max(p, q);
    }
    out.lo[r] = lo;
    out.hi[r] = hi;
  }
  return out;
}

}  // namespace rtwave
