// rtwave: real-time ray tracing on WebGPU. The one header a user includes.
//
//   rtwave::gpu::Device device = rtwave::gpu::Device::create();            // adapter + device
//   rtwave::Scene scene = rtwave::loadScene("atrium");                      // or a .gltf/.glb/.obj
//   rtwave::SceneAccel accel = rtwave::buildSceneAccel(scene);              // BLAS per mesh, CPU TLAS
//   rtwave::GpuScene gpuScene(device, scene, accel);                        // upload; GPU TLAS each frame
//   rtwave::WavefrontProgram program(device, {wgslSource, "my.wgsl"});      // depth: its "// rtwave: max-depth N", else 8
//   rtwave::Renderer renderer(device, program, gpuScene, {1280, 720});
//   renderer.renderFrame(scene.camera);                                     // one sample per pixel
//   std::vector<float> rgba = renderer.readImage();                         // RGBA float, top-left first
//
// The user stages are WGSL (see README, "User stages"): struct Payload, fn raygen(),
// fn closesthit(payload: Payload, hit: RtHit), fn miss(payload: Payload, ray: RtRayDesc) and optionally
// fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f; their own bindings go in @group(3).
// Plain compute shaders trace rays inline with RayQueryProgram (rtTraceClosest / rtTraceAny).
#pragma once

#include "rtwave/accel/scene_accel.h"  // IWYU pragma: export
#include "rtwave/camera.h"             // IWYU pragma: export
#include "rtwave/error.h"              // IWYU pragma: export
#include "rtwave/gpu/device.h"         // IWYU pragma: export
#include "rtwave/gpu/shader.h"         // IWYU pragma: export
#include "rtwave/image/display.h"      // IWYU pragma: export
#include "rtwave/image/image_io.h"     // IWYU pragma: export
#include "rtwave/loaders.h"            // IWYU pragma: export
#include "rtwave/programs.h"           // IWYU pragma: export
#include "rtwave/scene.h"              // IWYU pragma: export
#include "rtwave/trace/denoiser.h"     // IWYU pragma: export
#include "rtwave/trace/gpu_scene.h"    // IWYU pragma: export
#include "rtwave/trace/ray_query.h"    // IWYU pragma: export
#include "rtwave/trace/scene_footprint.h"  // IWYU pragma: export
#include "rtwave/trace/wavefront.h"    // IWYU pragma: export

