// The browser build's entry points: what web/js/rtwave.js calls. One renderer at a time: a scene, a
// program and a size, rebuilt when any of them changes. Strings go in as UTF-8 pointers; what comes
// back (JSON, pixels) stays valid until the next call. Errors are C++ throws, which reach JavaScript
// with their message (exceptions.cpp).
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "gpu/strings.h"
#include "programs/builtin_programs.h"
#include "rtwave/rtwave.h"
#include "rtwave/trace/frame_present.h"
#include "rtwave/trace/scene_footprint.h"
#include "gpu/commands.h"
#include "image/image_decode.h"
#include "scene/render_options.h"
#include "programs/aov_renderer.h"
#include "trace/frame_timing.h"

#define RTWAVE_EXPORT(name) extern "C" __attribute__((export_name(#name)))

namespace rtwave::web {
namespace {

struct Session {
  std::optional<gpu::Device> device;
  std::string sceneName;
  Scene scene;
  SceneAccel accel;
  std::unique_ptr<GpuScene> gpuScene;
  std::string programFile;
  std::unique_ptr<WavefrontProgram> program;
  std::unique_ptr<Renderer> renderer;
  std::optional<FramePresenter> presenter;
  WGPUTextureFormat presentFormat = WGPUTextureFormat_Undefined;
  Camera camera;
  uint32_t width = 640, height = 360;
  DisplayTransform display;
  ProgramDesc programDesc;          // the program as last set, to set again with another depth
  uint32_t maxDepthOption = 0;      // --max-depth (0: each program's own), kept across programs
  LightingOptions lighting;         // --env, --env-intensity, --sun, --sun-angle
  double time = 0;                  // --time: the pose of the scene's animations (SPEC §9)
  Sampler sampler = Sampler::Sobol; // --sampler
  LightSampler lightSampler = LightSampler::Tree;  // --light-sampler
  float fireflyClamp = 0;           // --firefly-clamp (0: off)
  bool denoise = false;             // --denoise: frames denoised before they are presented or read
  bool temporal = false;            // --temporal: a moving view's frames blended (as `rtwave view` does)
  bool sceneMoved = false;          // --time changed since the last frame (temporal accumulation keeps less)
  std::unique_ptr<GuidedDenoiser> denoiser;
  double shutterOpen = 0, shutterClose = 0;  // --shutter, seconds from --time
  std::optional<EnvironmentMap> envMap;  // rtw_set_env_map's, when lighting.env names it
  Sun sceneSun;                     // the scene's own lights, which the options replace or scale
  Environment sceneEnvironment;
  std::vector<std::string> warnings;
  std::string text;               // the last string returned
  std::vector<uint8_t> pixels;    // the last image returned
};

Session& session() {
  static Session s;
  return s;
}

const char* give(std::string text) {
  session().text = std::move(text);
  return session().text.c_str();
}

gpu::Device& device() {
  Session& s = session();
  if (!s.device) throw Error("rtw_open was not called: there is no WebGPU device yet");
  return *s.device;
}

void dropRenderer() {
  session().renderer.reset();
  session().presenter.reset();
  session().denoiser.reset();
}

// Uploads the scene with the lighting options applied to its own lights (as the CLI does).
void poseScene();

void uploadScene() {
  Session& s = session();
  dropRenderer();
  s.gpuScene.reset();
  s.scene.sun = s.sceneSun;
  s.scene.environment = s.sceneEnvironment;
  applyLighting(s.lighting, s.scene, s.envMap ? &*s.envMap : nullptr);
  s.gpuScene = std::make_unique<GpuScene>(device(), s.scene, s.accel);
  for (const std::string& note : s.gpuScene->notes()) s.warnings.push_back("note: " + note);
  poseScene();
}

// The GPU scene at --time, as `rtwave render --time` poses it.
void poseScene() {
  Session& s = session();
  if (!s.gpuScene || !s.scene.animation.moves()) return;
  const SceneAnimation& a = s.scene.animation;
  if (s.shutterClose > s.shutterOpen)
    s.gpuScene->setMotion(s.scene, evaluatePose(a, s.time + s.shutterOpen), evaluatePose(a, s.time + s.shutterClose),
                          s.time + s.shutterOpen, s.time + s.shutterClose);
  else
    s.gpuScene->setPose(s.scene, evaluatePose(a, s.time + s.shutterOpen));
}

void useScene(Scene scene, const std::string& name) {
  Session& s = session();
  dropRenderer();
  s.gpuScene.reset();
  s.scene = std::move(scene);
  s.sceneName = name;
  s.sceneSun = s.scene.sun;
  s.sceneEnvironment = s.scene.environment;
  requireSceneFits(s.scene, measureSceneFootprint(s.scene), device().limits(), device().adapterInfo().name());
  BlasBuildSettings blasSettings;
  blasSettings.maxRecordBytes = device().limits().maxStorageBufferBindingSize;
  s.accel = buildSceneAccel(s.scene, blasSettings);
  for (const std::string& note : s.accel.notes) s.warnings.push_back("note: " + note);
  const float aperture = s.camera.aperture, focus = s.camera.focusDistance;
  s.camera = s.scene.camera;
  s.camera.aperture = aperture;
  s.camera.focusDistance = focus;
  uploadScene();
}

Renderer& renderer() {
  Session& s = session();
  if (!s.gpuScene) throw Error("no scene is loaded (rtw_load_builtin or rtw_load_gltf)");
  if (!s.program) throw Error("no program is set (rtw_set_program)");
  if (!s.renderer) s.renderer = std::make_unique<Renderer>(device(), *s.program, *s.gpuScene, RenderTargetDesc{s.width, s.height, 2, 0, kDefaultRayStateBytes, s.sampler, s.fireflyClamp, s.lightSampler});
  return *s.renderer;
}

// --denoise and --temporal: the frame `r` just recorded, filtered in place on the GPU, the guides
// rendered again at each new accumulation (the view or the scene changed). Programs with their own
// resolve output display values, which the filters leave alone.
void denoiseFrame(Renderer& r) {
  Session& s = session();
  if (!(s.denoise || s.temporal) || s.program->hasResolve()) return;
  if (!s.denoiser)
    s.denoiser = std::make_unique<GuidedDenoiser>(device(), *s.gpuScene, s.width, s.height, kDefaultRayStateBytes,
                                                  GuidedDenoiser::kInteractiveAlbedoSamples, FrameFilters{s.denoise, s.temporal});
  s.denoiser->denoiseInPlace(r, s.camera, r.samples() == 1, s.sceneMoved);
  s.sceneMoved = false;
}

// A new accumulation: with --temporal at sample indices not used yet, so that each frame blended has
// samples of its own; else from 0 (a still image is the same whatever came before).
void restartAccumulation() {
  Session& s = session();
  if (!s.renderer) return;
  s.renderer->resetAccumulation(s.temporal ? s.renderer->firstSample() + s.renderer->samples() : 0);
}

nlohmann::json vec(Vec3 v) { return {v.x, v.y, v.z}; }

}  // namespace
}  // namespace rtwave::web

using namespace rtwave;
using namespace rtwave::web;

// Opens the device on the browser's adapter (navigator.gpu). Returns the adapter's name.
RTWAVE_EXPORT(rtw_open) const char* rtwOpen() {
  Session& s = session();
  if (!s.device) s.device.emplace(gpu::Device::create({}));
  return give(s.device->adapterInfo().name());
}

// The adapter and device: name, type, limits that matter to rtwave, timestamp support.
RTWAVE_EXPORT(rtw_adapter_json) const char* rtwAdapterJson() {
  const gpu::Device& d = device();
  const gpu::AdapterInfo& a = d.adapterInfo();
  nlohmann::json j = {{"name", a.name()},
                      {"vendor", a.vendor},
                      {"architecture", a.architecture},
                      {"description", a.description},
                      {"type", std::string(gpu::adapterTypeName(a.type))},
                      {"timestamps", d.hasFeature(WGPUFeatureName_TimestampQuery)},
                      {"maxStorageBufferBindingSize", d.limits().maxStorageBufferBindingSize},
                      {"maxBufferSize", d.limits().maxBufferSize},
                      {"maxStorageBuffersPerShaderStage", d.limits().maxStorageBuffersPerShaderStage},
                      {"limitNotes", d.limitNotes()}};
  return give(j.dump());
}

// triangle, cubes:N, atrium, atrium:N.
RTWAVE_EXPORT(rtw_load_builtin) void rtwLoadBuiltin(const char* name) {
  if (!isProceduralScene(name)) makeProceduralScene(name);  // throws the message naming the built-in scenes
  useScene(makeProceduralScene(name), name);
}

// A .gltf (with embedded or data: buffers) or .glb file's bytes; `name` stands for the file in messages.
RTWAVE_EXPORT(rtw_load_gltf) void rtwLoadGltf(const uint8_t* bytes, size_t size, const char* name) {
  LoadWarnings warnings;
  Scene scene = loadGltfFromMemory(std::span<const uint8_t>(bytes, size), name, &warnings);
  for (const std::string& w : warnings.messages) session().warnings.push_back("warning: " + w);
  useScene(std::move(scene), name);
}

// The program a scene renders with when none is named (triangle, stress or pathtracer).
RTWAVE_EXPORT(rtw_default_program) const char* rtwDefaultProgram(const char* scene) {
  return give(defaultProgramFor(scene));
}

// A built-in program by name (source null), or the user's WGSL `source`, messages naming `file`.
// `maxDepth` 0: the program's own.
RTWAVE_EXPORT(rtw_set_program) void rtwSetProgram(const char* name, const char* source, const char* file, uint32_t maxDepth) {
  Session& s = session();
  ProgramDesc desc;
  if (source == nullptr) {
    const auto builtin = findBuiltinProgram(name);
    if (!builtin) {
      std::string names;
      for (const BuiltinProgram& p : builtinPrograms()) names += (names.empty() ? "" : ", ") + p.name;
      throw Error(std::string("program ") + name + ": not a built-in program (" + names + ")");
    }
    desc.source = std::string(builtin->source);
    desc.file = builtin->name + ".wgsl";
    desc.maxDepth = s.maxDepthOption;
  } else {
    desc.source = source;
    desc.file = file;
    desc.maxDepth = maxDepth != 0 ? maxDepth : s.maxDepthOption;
  }
  dropRenderer();
  s.program.reset();
  s.program = std::make_unique<WavefrontProgram>(device(), desc);
  s.programFile = desc.file;
  s.programDesc = desc;
}

RTWAVE_EXPORT(rtw_set_size) void rtwSetSize(uint32_t width, uint32_t height) {
  Session& s = session();
  if (width == 0 || height == 0 || width > 8192 || height > 8192)
    throw Error("size " + std::to_string(width) + "x" + std::to_string(height) + ": each side must be 1 to 8192");
  if (width == s.width && height == s.height) return;
  dropRenderer();
  s.width = width;
  s.height = height;
}

// eye, target, up (3 floats each), then the vertical field of view in degrees. Restarts accumulation.
RTWAVE_EXPORT(rtw_set_camera) void rtwSetCamera(const float* v) {
  Session& s = session();
  s.camera.eye = {v[0], v[1], v[2]};
  s.camera.target = {v[3], v[4], v[5]};
  s.camera.up = {v[6], v[7], v[8]};
  s.camera.fovYDegrees = v[9];
  restartAccumulation();
}

nlohmann::json animationsJson(const SceneAnimation& a) {
  nlohmann::json out = nlohmann::json::array();
  for (const Animation& anim : a.animations) out.push_back({{"name", anim.name}, {"start", anim.start}, {"end", anim.end}});
  return out;
}

// The scene: its name, camera, bounds (for the fly camera's speed), mesh and triangle counts.
RTWAVE_EXPORT(rtw_scene_json) const char* rtwSceneJson() {
  const Session& s = session();
  const Aabb b = s.scene.worldBounds();
  nlohmann::json j = {{"name", s.sceneName},
                      {"eye", vec(s.camera.eye)},
                      {"target", vec(s.camera.target)},
                      {"up", vec(s.camera.up)},
                      {"fov", s.camera.fovYDegrees},
                      {"boundsMin", vec(b.lo)},
                      {"boundsMax", vec(b.hi)},
                      {"meshes", s.scene.meshes.size()},
                      {"instances", s.scene.instances.size()},
                      {"triangles", s.scene.meshTriangleCount()},
                      {"variants", s.scene.variants},
                      {"animations", animationsJson(s.scene.animation)},
                      {"duration", s.scene.animation.duration()},
                      {"time", s.time},
                      {"program", s.programFile}};
  return give(j.dump());
}

// Tone curve (0 none, 1 reinhard, 2 aces, 3 agx; rtwave.js takes the names) and exposure in stops,
// for pixels and presents.
RTWAVE_EXPORT(rtw_set_display) void rtwSetDisplay(uint32_t tonemap, float exposureEv) {
  if (tonemap > 3) throw Error("--tonemap " + std::to_string(tonemap) + ": 0 none, 1 reinhard, 2 aces, 3 agx");
  (void)parseNumberOption("--exposure", std::to_string(exposureEv));
  session().display = {Tonemap(tonemap), exposureEv};
}

// One option of `rtwave render`, by its CLI name, its value as the CLI takes it and checked the same
// way (the same words when refused): --env R,G,B (or the name rtw_set_env_map gave), --env-intensity,
// --sun off|x,y,z[,r,g,b], --sun-angle (these re-light the scene), --exposure, --tonemap, --max-depth
// (the program's rounds), --variant (a KHR_materials_variants name), --aperture, --focus-distance,
// --time (seconds: the pose of the scene's animations), --animation (the one to play), --shutter
// OPEN:CLOSE (motion blur, seconds from --time), --sampler sobol|independent, --light-sampler tree|power, --denoise 1|0,
// --temporal 1|0 (temporal accumulation of a moving view, as `rtwave view` does), --firefly-clamp K. An empty value
// restores the default.
RTWAVE_EXPORT(rtw_set_option) void rtwSetOption(const char* nameText, const char* valueText) {
  Session& s = session();
  const std::string name = nameText, value = valueText;
  auto number = [&](float fallback) { return value.empty() ? fallback : parseNumberOption(name, value); };
  auto relight = [&] {
    if (s.gpuScene) uploadScene();
  };
  if (name == "--env") {
    if (!value.empty() && isEnvColor(value)) (void)parseEnvColor(value);
    else if (!value.empty() && !s.envMap) throw Error("--env " + value + ": give the .hdr file's bytes with rtw_set_env_map");
    s.lighting.env = value;
    relight();
  } else if (name == "--env-intensity") {
    s.lighting.envIntensity = number(1);
    relight();
  } else if (name == "--sun") {
    if (!value.empty()) (void)parseSun(value);
    s.lighting.sun = value;
    relight();
  } else if (name == "--sun-angle") {
    s.lighting.sunAngle = number(-1);
    relight();
  } else if (name == "--exposure") {
    s.display.exposureEv = number(0);
  } else if (name == "--tonemap") {
    const std::optional<Tonemap> t = value.empty() ? std::optional<Tonemap>(Tonemap::None) : parseTonemap(value);
    if (!t) throw Error("--tonemap " + value + ": none, reinhard, aces or agx");
    s.display.tonemap = *t;
  } else if (name == "--max-depth") {
    s.maxDepthOption = uint32_t(number(0));
    s.programDesc.maxDepth = s.maxDepthOption;
    if (s.program) {
      dropRenderer();
      ProgramDesc desc = s.programDesc;
      s.program.reset();
      s.program = std::make_unique<WavefrontProgram>(device(), desc);
    }
  } else if (name == "--variant") {
    // Materials decide which instances are alpha-tested: the acceleration structures follow them.
    s.scene.selectVariant(value);
    dropRenderer();
    s.gpuScene.reset();
    BlasBuildSettings blasSettings;
    blasSettings.maxRecordBytes = device().limits().maxStorageBufferBindingSize;
    s.accel = buildSceneAccel(s.scene, blasSettings);
    uploadScene();
  } else if (name == "--time") {
    s.time = number(0);
    s.sceneMoved = true;
    poseScene();
  } else if (name == "--shutter") {
    if (value.empty()) s.shutterOpen = s.shutterClose = 0;
    else std::tie(s.shutterOpen, s.shutterClose) = parseShutter(value);
    poseScene();
  } else if (name == "--animation") {
    s.scene.animation.select(value);
    poseScene();
  } else if (name == "--sampler") {
    const std::optional<Sampler> sampler = value.empty() ? std::optional(Sampler::Sobol) : parseSampler(value);
    if (!sampler) throw Error("--sampler " + value + ": sobol or independent");
    s.sampler = *sampler;
    dropRenderer();
  } else if (name == "--light-sampler") {
    const std::optional<LightSampler> sampler = value.empty() ? std::optional(LightSampler::Tree) : parseLightSampler(value);
    if (!sampler) throw Error("--light-sampler " + value + ": tree or power");
    s.lightSampler = *sampler;
    dropRenderer();
  } else if (name == "--firefly-clamp") {
    s.fireflyClamp = number(0);
    dropRenderer();
  } else if (name == "--denoise" || name == "--temporal") {
    // A flag: "1" (or "on", "true") turns it on, "" (or "0", "off", "false") off.
    bool& flag = name == "--denoise" ? s.denoise : s.temporal;
    if (value == "1" || value == "on" || value == "true") flag = true;
    else if (value.empty() || value == "0" || value == "off" || value == "false") flag = false;
    else throw Error(name + " " + value + ": 1 (on) or 0 (off)");
    dropRenderer();
  } else if (name == "--aperture") {
    s.camera.aperture = number(0);
  } else if (name == "--focus-distance") {
    s.camera.focusDistance = number(0);
  } else {
    throw Error(name + ": not an option rtw_set_option takes (--env, --env-intensity, --sun, --sun-angle, --exposure, --tonemap, "
                "--max-depth, --variant, --aperture, --focus-distance, --time, --animation, --shutter, --sampler, --light-sampler, "
                "--denoise, --temporal, --firefly-clamp)");
  }
  restartAccumulation();
}

// An equirectangular Radiance .hdr environment from its bytes (decoded and checked as natively), used
// as --env `name`.
RTWAVE_EXPORT(rtw_set_env_map) void rtwSetEnvMap(const uint8_t* bytes, size_t size, const char* name) {
  Session& s = session();
  EnvironmentMap map = decodeEnvironmentMap({bytes, size}, std::string("--env ") + name);
  s.envMap = std::move(map);
  s.lighting.env = name;
  if (s.gpuScene) uploadScene();
  restartAccumulation();
}

// Renders `frames` more samples (accumulated) and waits for them. Returns the samples so far.
RTWAVE_EXPORT(rtw_render) uint32_t rtwRender(uint32_t frames) {
  Renderer& r = renderer();
  for (uint32_t i = 0; i < frames; ++i) {
    r.renderFrame(session().camera);
    r.waitFrame();
    denoiseFrame(r);
  }
  return r.samples();
}

// Submits one more sample without waiting (the viewer's frames; present and timings follow it).
RTWAVE_EXPORT(rtw_render_async) uint32_t rtwRenderAsync() {
  Renderer& r = renderer();
  r.renderFrame(session().camera);
  denoiseFrame(r);
  return r.samples();
}

RTWAVE_EXPORT(rtw_reset) void rtwReset() {
  restartAccumulation();
}

// The accumulated image as RGBA8 (width x height x 4 bytes), as the CLI writes its PNG.
RTWAVE_EXPORT(rtw_pixels) const uint8_t* rtwPixels() {
  Session& s = session();
  Renderer& r = renderer();
  r.waitFrame();
  const std::vector<float> image = r.readImage();
  s.pixels = s.program->hasResolve() ? toRgba8(image) : toDisplayRgba8(image, s.display);
  return s.pixels.data();
}

// The accumulated image as linear RGBA floats (width x height x 4), as the CLI writes its .pfm.
RTWAVE_EXPORT(rtw_image) const float* rtwImage() {
  Renderer& r = renderer();
  r.waitFrame();
  static std::vector<float> image;
  image = r.readImage();
  return image.data();
}

// The rays the last frame lost, as the CLI warns about them.
RTWAVE_EXPORT(rtw_stats_json) const char* rtwStatsJson() {
  const FrameStats st = renderer().readStats();
  nlohmann::json j = {{"primary", st.primary},   {"secondary", st.secondary},       {"shadow", st.shadow},
                      {"traced", st.traced},     {"overflowed", st.overflowed},     {"pastMaxDepth", st.pastMaxDepth},
                      {"samples", renderer().samples()}};
  return give(j.dump());
}

// Copies the last frame into a canvas texture (a handle from webgpu.js) of the session's size.
RTWAVE_EXPORT(rtw_present) void rtwPresent(WGPUTexture texture, uint32_t bgra) {
  Session& s = session();
  Renderer& r = renderer();
  const WGPUTextureFormat format = bgra != 0 ? WGPUTextureFormat_BGRA8Unorm : WGPUTextureFormat_RGBA8Unorm;
  if (!s.presenter || s.presentFormat != format) {
    s.presenter.reset();
    s.presenter.emplace(device(), s.width, s.height, format);
    s.presentFormat = format;
  }
  s.presenter->present(r, s.program->hasResolve() ? std::nullopt : std::optional(s.display), texture);
}

// Per-pass GPU times (the same measurement as `rtwave bench`): `warmup` frames, then the medians of
// `frames` frames, as JSON {timestamps, passes: [{name, medianMs, minMs, maxMs}], totalMs, wallMs, rays}.
RTWAVE_EXPORT(rtw_bench_json) const char* rtwBenchJson(uint32_t warmup, uint32_t frames) {
  Session& s = session();
  const FrameTimings t = measureFrames(renderer(), s.camera, warmup, frames);
  nlohmann::json passes = nlohmann::json::array();
  for (const PassStat& p : t.passes)
    passes.push_back({{"name", p.name}, {"medianMs", p.medianUs / 1000}, {"minMs", p.minUs / 1000}, {"maxMs", p.maxUs / 1000}});
  nlohmann::json j = {{"timestamps", t.timestamps},
                      {"frames", t.frames},
                      {"passes", passes},
                      {"totalMs", t.total.medianUs / 1000},
                      {"wallMs", t.wallSecondsPerFrame * 1000},
                      {"untimedPasses", t.untimedPasses},
                      {"rays", t.rays.traced}};
  return give(j.dump());
}

// The HUD: the newest frame's pass times as one line (hudLine, as `rtwave view` prints it), or ""
// while none has arrived since the last call (timestamps come back a frame or more late; "" always
// when the adapter has no timestamp-query).
RTWAVE_EXPORT(rtw_hud_line) const char* rtwHudLine() {
  Renderer& r = renderer();
  const std::optional<gpu::PassTimings> t = r.timer().poll();
  return give(t ? hudLine(r.passNames(), *t, r.readStats().traced) : std::string());
}

// Warnings and notes gathered since the last call (loader warnings, shrunk textures), one per line.
RTWAVE_EXPORT(rtw_take_warnings) const char* rtwTakeWarnings() {
  std::string text;
  for (const std::string& w : session().warnings) text += w + "\n";
  session().warnings.clear();
  return give(text);
}

// Memory for JavaScript to pass bytes and strings in.
RTWAVE_EXPORT(rtw_alloc) void* rtwAlloc(size_t size) { return std::malloc(size); }
RTWAVE_EXPORT(rtw_free) void rtwFree(void* p) { std::free(p); }
