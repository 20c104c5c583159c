// What `render`, `bench` and `view` share: the scene, program, size, camera and adapter options, and
// everything built from them.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "rtwave/rtwave.h"
#include "status_line.h"

namespace rtwave::cli {

struct FrameOptions {
  std::string scene;
  std::string program;   // built-in name or .wgsl file; empty: the scene's default
  std::string size = "640x360";
  std::string camera;    // "ex,ey,ez,tx,ty,tz,fov" or "ex,ey,ez,tx,ty,tz,ux,uy,uz,fov"; empty: the scene's
  std::string cameraPath; // a file of keyframed cameras (CameraPath); empty: none
  std::string variant;   // KHR_materials_variants name; empty: the file's default materials
  double time = 0;       // seconds (SPEC §9): the pose of the scene's animations
  std::string animation; // the one animation to play (name or index); empty: all
  std::string shutter;   // "OPEN:CLOSE", seconds from each frame's time (SPEC §9): motion blur; empty: none
  uint32_t maxDepth = 0; // 0: the program's own (`// rtwave: max-depth N`, else kDefaultMaxDepth)
  float aperture = 0;       // thin-lens diameter (Camera::aperture)
  float focusDistance = 0;  // 0: the distance from the eye to the camera's target
  std::string adapter;
  std::string mode = "wavefront";  // or "megakernel" (ExecutionMode)
  std::string sampler = "sobol";   // or "independent" (Sampler): what rtSample1D/2D draw
  std::string lightSampler = "tree";  // or "power" (LightSampler): how light samples choose emissive triangles
  float fireflyClamp = 0;          // RenderTargetDesc::fireflyClamp; 0: off
  std::string tlas = "ploc";       // or "lbvh" (TlasBuilder)
  uint32_t rayStateMb = uint32_t(kDefaultRayStateBytes / 1000000);  // RenderTargetDesc::maxRayStateBytes in MB; 0: unbounded
  // Lighting (SPEC §7). Empty: the scene's own.
  std::string env;                 // "R,G,B" (uniform radiance, linear) or an equirectangular .hdr file
  float envIntensity = 1.0f;       // multiplies the environment, the scene's or --env's
  std::string sun;                 // "off", or "x,y,z[,r,g,b]" (towards the sun; irradiance)
  float sunAngle = -1;             // the sun disc's angular diameter in degrees; < 0: the scene's
  // The GPU watchdog (DeviceOptions::gpuTimeoutSeconds). A whole 7680x4320 atrium frame of the
  // sponza program (depth 2) took 154 s on lavapipe with 2 busy cores: the default leaves room for
  // deeper programs at 8K.
  double gpuTimeout = kDefaultGpuTimeoutSeconds;
  static constexpr double kDefaultGpuTimeoutSeconds = 600;
};

// Registers the shared options on `cmd` (SCENE positional, --program, --size, --camera, --variant, --time, --animation, --max-depth,
// --mode, --tlas, --ray-state-mb, --env, --env-intensity, --sun, --sun-angle, --aperture, --focus-distance, --adapter,
// --gpu-timeout).
void addFrameOptions(CLI::App* cmd, FrameOptions& options);

// --tonemap and --exposure: how linear radiance becomes a PNG or a window's pixels.
void addDisplayOptions(CLI::App* cmd, DisplayTransform& display);

// The scene's lights as --env, --env-intensity and --sun change them. Throws rtwave::Error.
void applyLighting(const FrameOptions& options, Scene& scene);

// Keyframed cameras (`--camera-path FILE`): one key a line, its time in seconds and a camera as
// --camera takes it ("2.5 0,1,5,0,1,0,45"); blank lines and lines from '#' are skipped. Times
// increase. Between keys the eye, target, up and field of view go linearly; before the first and
// after the last the camera holds.
struct CameraPath {
  std::vector<std::pair<double, Camera>> keys;
  [[nodiscard]] Camera at(double seconds) const;
};
// Throws rtwave::Error naming the file and line of what is wrong.
CameraPath loadCameraPath(const std::string& file);

struct FrameSetup {
  gpu::Device device;
  Scene scene;
  SceneAccel accel;
  std::unique_ptr<GpuScene> gpuScene;
  std::unique_ptr<WavefrontProgram> program;
  std::string programName;
  Camera camera;
  uint32_t width = 0, height = 0;
  uint64_t maxRayStateBytes = kDefaultRayStateBytes;
  Sampler sampler = Sampler::Sobol;
  LightSampler lightSampler = LightSampler::Tree;
  float fireflyClamp = 0;
  double shutterOpen = 0, shutterClose = 0;  // --shutter, from each frame's time
  bool cameraFollowsScene = true;             // no --camera: an animated file camera moves with setTime
  std::optional<CameraPath> cameraPath;       // --camera-path: the camera at each frame's time
  std::string programSource;                 // the WGSL compiled (a job's identity, shard.h)

  // Poses the scene at `seconds` for the frames rendered next (a scene that does not move stays),
  // blurred over --shutter.
  void setTime(double seconds);

  // The frame's render target: its size and ray-state bound, `raysPerPixel` slots per pixel.
  [[nodiscard]] RenderTargetDesc target(uint32_t raysPerPixel = 2) const {
    return {width, height, raysPerPixel, 0, maxRayStateBytes, sampler, fireflyClamp, lightSampler};
  }
};

// Loads the scene, builds its structures, compiles the program (or `sourceOverride`, at the depth it
// declares), saying on `status` which. A scene that moves is posed at --time on the GPU (setPose), as
// every frame of a sequence is, so that a frame rendered alone and in a sequence are the same.
// Throws rtwave::Error with a one-line message.
FrameSetup prepareFrame(const FrameOptions& options, StatusLine& status, const std::string* sourceOverride = nullptr);

// Shows, as the status line's detail, each stage of the renderer's frames as the GPU finishes it: the
// first frame's (lavapipe compiles each pipeline when it first runs, inside it), and every frame's when
// frames take over a second, unless `firstFrameOnly` (benchmarks keep one submit a frame).
void showStageProgress(Renderer& renderer, StatusLine& status, bool firstFrameOnly = false);

// The renderer's first frame, waited for, its stages on `status` after `label`; later frames stay one
// submit each (bench and view: their frames are timed or presented).
void renderFirstFrame(Renderer& renderer, const Camera& camera, StatusLine& status, const std::string& label);

// One warning line each for rays a frame lost: past the program's last round (with the depth to raise),
// over the ray buffer, or none emitted by raygen at all.
void warnAboutLostRays(const FrameStats& stats, const WavefrontProgram& program);

// The 8-bit image shown or written as PNG: a program without a resolve stage outputs linear radiance,
// which goes through `display` (tone curve, exposure, sRGB); a program with one already wrote
// display values.
std::vector<uint8_t> displayPixels(const WavefrontProgram& program, const std::vector<float>& rgba,
                                   const DisplayTransform& display);

// Output files by extension: .png and .jpg/.jpeg (8-bit, display-referred), .pfm and .exr (linear floats).
enum class ImageKind { Png, Jpeg, Pfm, Exr };
ImageKind imageKind(const std::string& path);  // throws CLI::ValidationError for anything else

// Writes an image where `path` says: .pfm/.exr get the first `floatChannels` (1 or 3) of each RGBA float
// pixel; .png/.jpg get what `display` makes of them. PNG and OpenEXR files carry `tags`. Written
// atomically (writeAtomically).
void writeImage(const std::string& path, uint32_t width, uint32_t height, const std::vector<float>& rgba, int floatChannels,
                const std::function<std::vector<uint8_t>(const std::vector<float>&)>& display, const ImageTags& tags = {});

// Writes through `write` to a temporary file beside `path` (with its extension), then renames it over
// `path`, so that a task killed mid-write never leaves a partial file where a finished one is expected.
void writeAtomically(const std::string& path, const std::function<void(const std::string& temporary)>& write);

// A CLI11 check from a parser that throws CLI::ValidationError: its message, or "" when `text` parses
// (--size with parseSize, -o and --screenshot with imageKind, ...).
template <typename Parse>
auto checkWith(Parse parse) {
  return [parse](const std::string& text) -> std::string {
    try {
      parse(text);
      return {};
    } catch (const CLI::ValidationError& e) {
      return e.what();
    } catch (const rtwave::Error& e) {  // the library's shared parsers (scene/render_options.h)
      return e.what();
    }
  };
}

// The long names of the options given on `cmd`'s command line ("--spp").
std::vector<std::string> givenOptions(const CLI::App& cmd);
// One warning for each of `options` that was given: "--X is ignored: <why>".
void warnIgnored(const std::vector<std::string>& given, std::initializer_list<const char*> options, const std::string& why);

// A float in the shortest form that reads back as the same float (1.7, not 1.70000005).
std::string formatFloat(float v);
std::string formatVec(Vec3 v);  // "x,y,z"
// The camera as `--camera` takes it, so it can be copied, changed and passed back.
std::string cameraOption(const Camera& c);

// A numeric option's check: the whole text a number (a whole one when `integer`), finite, in
// [lo, hi]; the message says which failed. NaN and infinities never pass.
CLI::Validator numberIn(double lo, double hi, bool integer = false);
// The check of one of the shared numeric options (scene/render_options.h: kNumberOptions).
CLI::Validator numberIn(std::string_view name);

// --frames A:B[:STEP] (SPEC §9): frames A..B inclusive, every STEP-th; throws CLI::ValidationError.
struct FrameRange {
  int64_t first = 0, last = 0, step = 1;
  [[nodiscard]] std::vector<int64_t> frames() const;
};
FrameRange parseFrames(const std::string& text);
// `pattern` with its one printf-style frame number (%d, %04d; %% is a percent sign) replaced by
// `frame`; throws CLI::ValidationError when it has none, or more than one.
std::string frameFileName(const std::string& pattern, int64_t frame);

// "WxH" -> (W, H); throws CLI::ValidationError.
std::pair<uint32_t, uint32_t> parseSize(const std::string& text);
Camera parseCamera(const std::string& text, const Camera& fallback);

}  // namespace rtwave::cli
