// rtwave view SCENE: an interactive window. Mouse drag looks around, W/A/S/D move, Q/E go down/up,
// Shift runs, Esc quits. The HUD line (per-pass GPU times, about once a second) goes to the title and
// stdout. --frames N --screenshot FILE renders N frames and saves the last one.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.h"
#include "frame_setup.h"
#include "programs/aov_renderer.h"
#include "trace/frame_timing.h"
#include "window_surface.h"

namespace rtwave::cli {

namespace {

struct ViewOptions {
  FrameOptions frame;
  DisplayTransform display;
  uint32_t frames = 0;  // 0: until the window closes
  std::string screenshot;
  bool animate = false;
  bool denoise = false;  // --denoise (SPEC §10)
  bool noTemporal = false;  // --no-temporal: a moving view shows its raw samples
  std::vector<std::string> given;  // the options on the command line
};

// A first-person camera: eye, yaw and pitch (radians), the scene's up and field of view.
struct FlyCamera {
  Vec3 eye;
  float yaw = 0, pitch = 0;
  Camera base;

  explicit FlyCamera(const Camera& c) : eye(c.eye), base(c) {
    const Vec3 f = normalize(c.target - c.eye);
    yaw = std::atan2(f.x, -f.z);
    pitch = std::asin(std::clamp(f.y, -1.0f, 1.0f));
  }
  [[nodiscard]] Vec3 forward() const {
    return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
  }
  // The lens keeps the starting view's plane of focus.
  [[nodiscard]] Camera camera() const {
    const float focus = base.focusDistance > 0 ? base.focusDistance : length(base.target - base.eye);
    return {eye, eye + forward(), base.up, base.fovYDegrees, base.aperture, focus};
  }
};

// Turns every instance about its own centre, `seconds` into the animation.
std::vector<Instance> animated(const Scene& scene, float seconds) {
  std::vector<Instance> out = scene.instances;
  for (size_t i = 0; i < out.size(); ++i) {
    const Mat3x4& m = scene.instances[i].objectToWorld;
    const Vec3 centre{m.m[0][3], m.m[1][3], m.m[2][3]};
    const float angle = seconds * (0.5f + float(i % 7) * 0.15f);
    out[i].objectToWorld = Mat3x4::translation(centre) * Mat3x4::rotation(normalize(Vec3{0.2f, 1.0f, 0.1f}), angle) *
                           Mat3x4::translation(-centre) * m;
  }
  return out;
}

int runView(const ViewOptions& o) {
  std::optional<StatusLine> status(std::in_place);
  FrameSetup s = prepareFrame(o.frame, *status);
  if (s.program->hasResolve())
    warnIgnored(o.given, {"--tonemap", "--exposure"}, s.program->file() + " declares its own resolve, which makes the display values");
  Renderer renderer(s.device, *s.program, *s.gpuScene, s.target());
  // --denoise, and temporal accumulation (unless --no-temporal) for programs that output linear
  // radiance: the AOV program renders the guides when the view changes; every frame is filtered on
  // the GPU before it is shown.
  if (o.denoise && s.program->hasResolve())
    throw Error("--denoise filters linear radiance, and " + s.program->file() + " declares its own resolve stage, which outputs "
                "display values: drop --denoise or the program's resolve");
  const FrameFilters filters{o.denoise, !o.noTemporal && !s.program->hasResolve()};
  std::unique_ptr<GuidedDenoiser> denoiser;
  if (filters.spatial || filters.temporal) {
    status->set("compiling shaders for the denoiser's AOVs");
    denoiser = std::make_unique<GuidedDenoiser>(s.device, *s.gpuScene, s.width, s.height, s.maxRayStateBytes,
                                                GuidedDenoiser::kInteractiveAlbedoSamples, filters);
    showStageProgress(denoiser->guideRenderer(), *status);
  }
  renderFirstFrame(renderer, s.camera, *status, "first frame");
  if (denoiser) denoiser->denoiseInPlace(renderer, s.camera, true);
  status.reset();  // from here the HUD reports, once a second
  WindowSurface window(s.device, s.width, s.height, "rtwave " + o.frame.scene);
  FlyCamera fly(s.camera);
  const float speed = std::max(0.5f, length(s.scene.worldBounds().extent()) * 0.15f);  // metres per second
  double lastX = 0, lastY = 0;
  glfwGetCursorPos(window.window(), &lastX, &lastY);
  const auto start = std::chrono::steady_clock::now();
  auto last = start, lastHud = start;
  uint64_t rays = 0;
  bool cWasDown = false, spaceWasDown = false;
  // The scene's animations play from --time, looping over their span; space pauses and resumes.
  const SceneAnimation& animation = s.scene.animation;
  bool playing = !animation.animations.empty();
  double sceneTime = o.frame.time;
  for (uint32_t frame = 0; o.frames == 0 || frame < o.frames; ++frame) {
    glfwPollEvents();
    if (window.shouldClose() || glfwGetKey(window.window(), GLFW_KEY_ESCAPE) == GLFW_PRESS) break;
    const auto now = std::chrono::steady_clock::now();
    const float dt = std::chrono::duration<float>(now - last).count();
    last = now;
    bool moved = false;
    double x = 0, y = 0;
    glfwGetCursorPos(window.window(), &x, &y);
    if (glfwGetMouseButton(window.window(), GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS && (x != lastX || y != lastY)) {
      fly.yaw += float(x - lastX) * 0.004f;
      fly.pitch = std::clamp(fly.pitch - float(y - lastY) * 0.004f, -1.5f, 1.5f);
      moved = true;
    }
    lastX = x;
    lastY = y;
    const float step = speed * dt * (glfwGetKey(window.window(), GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ? 4.0f : 1.0f);
    const Vec3 f = fly.forward(), r = normalize(cross(f, fly.base.up));
    const std::pair<int, Vec3> keys[] = {{GLFW_KEY_W, f}, {GLFW_KEY_S, -f}, {GLFW_KEY_D, r}, {GLFW_KEY_A, -r},
                                         {GLFW_KEY_E, fly.base.up}, {GLFW_KEY_Q, -fly.base.up}};
    for (const auto& [key, dir] : keys)
      if (glfwGetKey(window.window(), key) == GLFW_PRESS) {
        fly.eye = fly.eye + dir * step;
        moved = true;
      }
    // C prints the camera as it is now, as an argument that renders this view.
    const bool cDown = glfwGetKey(window.window(), GLFW_KEY_C) == GLFW_PRESS;
    if (cDown && !cWasDown) std::cout << "camera: --camera " << cameraOption(fly.camera()) << std::endl;
    cWasDown = cDown;
    const bool spaceDown = glfwGetKey(window.window(), GLFW_KEY_SPACE) == GLFW_PRESS;
    if (spaceDown && !spaceWasDown && !animation.animations.empty()) playing = !playing;
    spaceWasDown = spaceDown;
    if (playing) {
      sceneTime += dt;
      if (const double span = animation.duration(); span > 0 && sceneTime > span) sceneTime = std::fmod(sceneTime, span);
      s.setTime(sceneTime);
      moved = true;
    }
    if (o.animate) {
      // Instances move every frame: the GPU rebuilds the TLAS from the new transforms.
      s.gpuScene->setInstances(animated(s.scene, std::chrono::duration<float>(now - start).count()));
      moved = true;
    }
    // A still view converges; a moving one starts over, at sample indices it has not used, so that the
    // frames temporal accumulation blends have samples of their own.
    if (moved) renderer.resetAccumulation(renderer.firstSample() + renderer.samples());
    renderer.renderFrame(fly.camera());
    // The GPU watchdog: a frame that never finishes is reported here, before presenting could block on it.
    renderer.waitFrame();
    if (denoiser) denoiser->denoiseInPlace(renderer, fly.camera(), moved, playing || o.animate);
    window.present(renderer, s.program->hasResolve() ? std::nullopt : std::optional<DisplayTransform>(o.display));
    if (auto t = renderer.timer().poll(); t && std::chrono::duration<double>(now - lastHud).count() >= 1.0) {
      lastHud = now;
      rays = renderer.readStats().traced;
      const std::string hud = hudLine(renderer.passNames(), *t, rays);
      std::cout << hud << std::endl;
      window.setTitle("rtwave " + o.frame.scene + " | " + hud);
    }
  }
  s.device.waitIdle();
  warnAboutLostRays(renderer.readStats(), *s.program);
  if (!o.screenshot.empty()) {
    writeImage(o.screenshot, s.width, s.height, renderer.readImage(), 3,
               [&](const std::vector<float>& v) { return displayPixels(*s.program, v, o.display); });
    std::cout << "wrote " << o.screenshot << "\n";
  }
  return 0;
}

}  // namespace

Command addViewCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("view", "Open an interactive window (mouse drag looks, WASD/QE move, space pauses the "
                                               "scene's animations, Esc quits)");
  auto o = std::make_shared<ViewOptions>();
  addFrameOptions(cmd, o->frame);
  addDisplayOptions(cmd, o->display);
  cmd->add_option("--frames", o->frames, "render this many frames, then close (0: until closed)")
      ->option_text("N")->capture_default_str()->check(numberIn(0, 1e9, true));
  cmd->add_option("--screenshot", o->screenshot,
                  "save the last frame: .png or .jpg (as shown), .pfm or .exr (linear radiance)")
      ->option_text("FILE")
      ->check(checkWith(imageKind));
  cmd->add_flag("--denoise", o->denoise,
                "show every frame denoised (render --denoise's filter, on the GPU; the guides are rendered again when the "
                "view moves)");
  cmd->add_flag("--no-temporal", o->noTemporal,
                "show a moving view's raw samples: no temporal accumulation (by default each frame is blended with the "
                "last ones, reprojected through the first hits, where they saw the same surface)");
  cmd->add_flag("--animate", o->animate, "turn every instance each frame (the TLAS is rebuilt on the GPU every frame anyway)");
  return {cmd, [o, cmd] {
            o->given = givenOptions(*cmd);
            return runView(*o);
          }};
}

}  // namespace rtwave::cli
