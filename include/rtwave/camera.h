// The camera and the primary-ray convention every rtwave program, AOV and test uses.
//
// Right-handed world, +Y up unless the camera's `up` says otherwise. A camera is an eye, a target,
// an up vector and a vertical field of view in degrees:
//   forward = normalize(target - eye), right = normalize(cross(forward, up)), up' = cross(right, forward).
// Pixel (0, 0) is the top-left pixel of a W x H image; rays go through pixel centres. The primary ray
// of pixel (x, y) starts at the eye with direction
//   normalize(forward + sx * tan(fov/2) * (W/H) * right + sy * tan(fov/2) * up')
//   sx = 2 (x + 0.5) / W - 1,   sy = 1 - 2 (y + 0.5) / H
// so the aspect ratio widens the horizontal field and the vertical one stays `fovYDegrees`.
// A sub-pixel jitter (jx, jy) in [0, 1) replaces the 0.5 offsets. The depth AOV is the hit distance t
// along that normalized direction.
//
// A thin lens (aperture > 0) moves each ray's origin to a point of the lens disc, eye + the disc's
// offset along right and up', and aims it at the point where the pinhole ray meets the plane of focus
// (perpendicular to forward, focusDistance from the eye), so that plane stays sharp. Programs get this
// ray from rtCameraRayLens; rtCameraRay and the AOVs keep the pinhole.
#pragma once

#include "rtwave/math.h"

namespace rtwave {

struct Camera {
  Vec3 eye{0, 0, 3};
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  float fovYDegrees = 60.0f;
  float aperture = 0.0f;       // lens diameter, in scene units; 0: a pinhole (everything sharp)
  float focusDistance = 0.0f;  // distance of the plane of focus from the eye; 0: |target - eye|
};

struct Ray {
  Vec3 origin;
  Vec3 direction;  // not necessarily normalized; t is measured in units of |direction|
  float tMin = 0.0f;
  float tMax = std::numeric_limits<float>::infinity();
};

// The orthonormal basis of the convention above.
struct CameraBasis {
  Vec3 forward, right, up;
  float tanHalfFov = 0;
};
CameraBasis cameraBasis(const Camera& camera);

// The primary ray through pixel (x, y) of a width x height image; `jitter` = (0.5, 0.5) is the centre.
Ray primaryRay(const Camera& camera, uint32_t x, uint32_t y, uint32_t width, uint32_t height,
               Vec2 jitter = {0.5f, 0.5f});

}  // namespace rtwave
