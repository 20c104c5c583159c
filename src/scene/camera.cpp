#include "rtwave/camera.h"

namespace rtwave {

CameraBasis cameraBasis(const Camera& camera) {
  CameraBasis b;
  b.forward = normalize(camera.target - camera.eye);
  b.right = normalize(cross(b.forward, camera.up));
  b.up = cross(b.right, b.forward);
  b.tanHalfFov = std::tan(camera.fovYDegrees * 0.5f * 3.14159265358979f / 180.0f);
  return b;
}

Ray primaryRay(const Camera& camera, uint32_t x, uint32_t y, uint32_t width, uint32_t height, Vec2 jitter) {
  const CameraBasis b = cameraBasis(camera);
  const float sx = 2.0f * (float(x) + jitter.x) / float(width) - 1.0f;
  const float sy = 1.0f - 2.0f * (float(y) + jitter.y) / float(height);
  const float aspect = float(width) / float(height);
  Ray ray;
  ray.origin = camera.eye;
  ray.direction = normalize(b.forward + b.right * (sx * b.tanHalfFov * aspect) + b.up * (sy * b.tanHalfFov));
  return ray;
}

}  // namespace rtwave
