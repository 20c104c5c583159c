#include "frame_setup.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <tuple>

#include "programs/builtin_programs.h"
#include "rtwave/trace/scene_footprint.h"
#include "scene/render_options.h"

namespace rtwave::cli {

namespace {

// "a,b,c,..." (or "a b c", or both) -> floats; throws CLI::ValidationError naming the item that is
// not a finite number.
std::vector<float> parseNumbers(const std::string& text) {
  try {
    return parseNumberList(text);
  } catch (const Error& e) {
    throw CLI::ValidationError(e.what());
  }
}


}  // namespace

std::vector<std::string> givenOptions(const CLI::App& cmd) {
  std::vector<std::string> out;
  for (const CLI::Option* option : cmd.get_options())
    if (option->count() > 0) out.push_back(option->get_name(false, true).substr(0, option->get_name(false, true).find(',')));
  return out;
}

void warnIgnored(const std::vector<std::string>& given, std::initializer_list<const char*> options, const std::string& why) {
  for (const char* option : options)
    if (std::find(given.begin(), given.end(), option) != given.end()) {
      StatusLine::clear();
      std::cerr << "rtwave: warning: " << option << " is ignored: " << why << "\n";
    }
}

std::string formatFloat(float v) {
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, v);  // shortest form that reads back the same
  return error == std::errc() ? std::string(text, end) : std::to_string(v);
}

std::string formatVec(Vec3 v) { return formatFloat(v.x) + "," + formatFloat(v.y) + "," + formatFloat(v.z); }

std::string cameraOption(const Camera& c) {
  return formatVec(c.eye) + "," + formatVec(c.target) + "," + formatVec(c.up) + "," + formatFloat(c.fovYDegrees);
}

CLI::Validator numberIn(std::string_view name) {
  const NumberOption& o = numberOption(name);
  return numberIn(o.lo, o.hi, o.integer);
}

CLI::Validator numberIn(double lo, double hi, bool integer) {
  return CLI::Validator(
      [=](std::string& text) -> std::string { return numberProblem(text, lo, hi, integer).value_or(""); },
      std::string(integer ? "INT" : "NUMBER") + " in [" + formatFloat(float(lo)) + ", " + formatFloat(float(hi)) + "]");
}

std::vector<int64_t> FrameRange::frames() const {
  std::vector<int64_t> out;
  for (int64_t f = first; f <= last; f += step) out.push_back(f);
  return out;
}

FrameRange parseFrames(const std::string& text) {
  FrameRange r;
  long long a = 0, b = 0, step = 1;
  char c1 = 0, c2 = 0, extra = 0;
  std::istringstream in(text);
  const bool ok = bool(in >> a >> c1 >> b) && c1 == ':' && (!(in >> c2) || (c2 == ':' && bool(in >> step))) && !(in >> extra);
  if (!ok || step < 1 || b < a || a < -1000000 || b > 1000000 || (b - a) / step >= 100000)
    throw CLI::ValidationError("\"" + text + "\" is not FIRST:LAST[:STEP] (whole frame numbers within +-10^6, FIRST <= LAST, "
                               "STEP >= 1, at most 100000 frames), e.g. 0:47 or 0:240:10");
  r.first = a, r.last = b, r.step = step;
  return r;
}

std::string frameFileName(const std::string& pattern, int64_t frame) {
  std::string out;
  int fields = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zeros = j < pattern.size() && pattern[j] == '0';
    if (zeros) ++j;
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100) width = width * 10 + (pattern[j++] - '0');
    if (j >= pattern.size() || pattern[j] != 'd' || width > 32)
      throw CLI::ValidationError("\"" + pattern + "\": a % must start a frame number such as %d or %04d (%% for a percent sign)");
    std::string number = std::to_string(frame < 0 ? -frame : frame);
    if (number.size() + (frame < 0) < size_t(width)) number.insert(0, size_t(width) - number.size() - (frame < 0), zeros ? '0' : ' ');
    out += (frame < 0 ? "-" : "") + number;
    ++fields;
    i = j;
  }
  if (fields != 1)
    throw CLI::ValidationError("\"" + pattern + "\": with --frames the output needs one frame number, such as out_%04d.png (it has " +
                               std::to_string(fields) + ")");
  return out;
}

std::pair<uint32_t, uint32_t> parseSize(const std::string& text) {
  unsigned w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w == 0 || h == 0 || w > 16384 || h > 16384)
    throw CLI::ValidationError("\"" + text + "\" is not WIDTHxHEIGHT (1..16384 each), e.g. 640x360");
  return {w, h};
}

Camera parseCamera(const std::string& text, const Camera& fallback) {
  if (text.empty()) return fallback;
  const std::vector<float> v = parseNumbers(text);
  Camera c = fallback;
  if (v.size() == 7) {
    c = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {0, 1, 0}, v[6]};
  } else if (v.size() == 10) {
    c = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}, v[9]};
  } else {
    throw CLI::ValidationError("needs 7 numbers (eye, target, vertical fov) or 10 (eye, target, up, fov)");
  }
  if (!(c.fovYDegrees > 0 && c.fovYDegrees < 180)) throw CLI::ValidationError("the field of view must be in (0, 180) degrees");
  if (length(c.target - c.eye) == 0) throw CLI::ValidationError("eye and target coincide");
  if (length(cross(c.target - c.eye, c.up)) == 0) throw CLI::ValidationError("up is parallel to the view direction");
  return c;
}

Camera CameraPath::at(double seconds) const {
  if (seconds <= keys.front().first) return keys.front().second;
  if (seconds >= keys.back().first) return keys.back().second;
  const auto next = std::upper_bound(keys.begin(), keys.end(), seconds, [](double t, const auto& key) { return t < key.first; });
  const auto& [t1, b] = *next;
  const auto& [t0, a] = *(next - 1);
  const float u = float((seconds - t0) / (t1 - t0));
  const auto mix = [u](Vec3 p, Vec3 q) { return p + (q - p) * u; };
  Camera c = a;
  c.eye = mix(a.eye, b.eye);
  c.target = mix(a.target, b.target);
  c.up = mix(a.up, b.up);
  c.fovYDegrees = a.fovYDegrees + (b.fovYDegrees - a.fovYDegrees) * u;
  // Keys that each make a camera can meet halfway in one that does not (an up along the view).
  if (length(c.target - c.eye) == 0 || length(cross(c.target - c.eye, c.up)) == 0) c = u < 0.5f ? a : b;
  return c;
}

CameraPath loadCameraPath(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error("--camera-path " + file + ": no such file");
  CameraPath path;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string text = line.substr(0, line.find('#'));
    const size_t start = text.find_first_not_of(" \t\r");
    if (start == std::string::npos) continue;
    const size_t split = text.find_first_of(" \t", start);
    const std::string where = file + ":" + std::to_string(number) + ": ";
    if (split == std::string::npos) throw Error(where + "a key is a time and a camera (\"2.5 0,1,5,0,1,0,45\")");
    double t = 0;
    try {
      size_t used = 0;
      t = std::stod(text.substr(start, split - start), &used);
      if (used != split - start || !std::isfinite(t)) throw std::invalid_argument("time");
    } catch (const std::exception&) {
      throw Error(where + "\"" + text.substr(start, split - start) + "\" is not a time in seconds");
    }
    if (!path.keys.empty() && t <= path.keys.back().first)
      throw Error(where + "the times must increase (" + formatFloat(float(t)) + " follows " + formatFloat(float(path.keys.back().first)) + ")");
    try {
      path.keys.push_back({t, parseCamera(text.substr(split + 1), Camera{})});
    } catch (const CLI::ValidationError& e) {
      throw Error(where + "the camera " + e.what());
    }
  }
  if (path.keys.empty()) throw Error("--camera-path " + file + ": no keys (lines of a time and a camera)");
  return path;
}

ImageKind imageKind(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return ImageKind::Png;
  if (ext == ".jpg" || ext == ".jpeg") return ImageKind::Jpeg;
  if (ext == ".pfm") return ImageKind::Pfm;
  if (ext == ".exr") return ImageKind::Exr;
  throw CLI::ValidationError("\"" + path + "\": the extension must be .png or .jpg (tone-mapped, sRGB), .pfm or .exr " +
                             "(linear radiance)");
}

void writeImage(const std::string& path, uint32_t width, uint32_t height, const std::vector<float>& rgba, int floatChannels,
                const std::function<std::vector<uint8_t>(const std::vector<float>&)>& display, const ImageTags& tags) {
  writeAtomically(path, [&](const std::string& file) {
    switch (imageKind(path)) {
      case ImageKind::Pfm: writePfm(file, width, height, rgba, floatChannels); break;
      case ImageKind::Exr: writeExr(file, width, height, rgba, floatChannels, tags); break;
      case ImageKind::Png: writePng(file, width, height, display(rgba), tags); break;
      case ImageKind::Jpeg: writeJpeg(file, width, height, display(rgba)); break;
    }
  });
}

void writeAtomically(const std::string& path, const std::function<void(const std::string& temporary)>& write) {
  const std::filesystem::path target(path);
  const std::filesystem::path temporary =
      target.parent_path() / ("." + target.stem().string() + ".rtwave-" + std::to_string(::getpid()) + target.extension().string());
  try {
    write(temporary.string());
    std::filesystem::rename(temporary, target);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(temporary, ec);
    throw;
  }
}

void warnAboutLostRays(const FrameStats& stats, const WavefrontProgram& program) {
  if (stats.primary == 0 || stats.pastMaxDepth > 0 || stats.overflowed > 0) StatusLine::clear();
  if (stats.primary == 0)
    std::cerr << "rtwave: warning: " << program.file() << ": raygen emitted no rays (rtEmitPrimaryRay); the image is only what "
              << "raygen accumulated\n";
  if (stats.pastMaxDepth > 0)
    std::cerr << "rtwave: warning: " << program.file() << ": " << stats.pastMaxDepth << " rays emitted in the last round ("
              << program.maxDepth() << ") were dropped; raise the depth with --max-depth or a line \"// rtwave: max-depth N\" "
              << "in the program, or test rtCanEmit() before rtEmitRay\n";
  if (stats.overflowed > 0)
    std::cerr << "rtwave: warning: " << stats.overflowed << " rays found the ray buffer full and were not traced\n";
}

std::vector<uint8_t> displayPixels(const WavefrontProgram& program, const std::vector<float>& rgba,
                                   const DisplayTransform& display) {
  return program.hasResolve() ? toRgba8(rgba) : toDisplayRgba8(rgba, display);
}

void addDisplayOptions(CLI::App* cmd, DisplayTransform& display) {
  cmd->add_option_function<std::string>(
         "--tonemap", [&display](const std::string& name) { display.tonemap = *parseTonemap(name); },
         "tone curve for PNG output and the window, before sRGB encoding: none (clamp), reinhard, aces, agx "
         "(default: none). .pfm/.exr hold linear radiance, untouched; programs with their own resolve are not "
         "tone-mapped")
      ->check(CLI::IsMember({"none", "reinhard", "aces", "agx"}));
  cmd->add_option("--exposure", display.exposureEv, "exposure in stops (EV) for PNG output and the window: radiance x 2^EV")
      ->option_text("EV")
      ->capture_default_str()
      ->check(numberIn("--exposure"));
}

void applyLighting(const FrameOptions& o, Scene& scene) {
  const LightingOptions lighting{o.env, o.envIntensity, o.sun, o.sunAngle};
  if (!o.env.empty() && !isEnvColor(o.env)) {
    const EnvironmentMap map = loadEnvironmentMap(o.env);
    rtwave::applyLighting(lighting, scene, &map);
  } else {
    rtwave::applyLighting(lighting, scene);
  }
}

void addFrameOptions(CLI::App* cmd, FrameOptions& o) {
  cmd->add_option("scene", o.scene, "triangle, cubes:N (1..64), atrium, atrium:N (N copies, 1..64), materials, lamps:N (N lamps), terrain:N (one mesh of about N triangles), or a .gltf/.glb/.obj file")
      ->required();
  std::string programs;
  for (const BuiltinProgram& p : builtinPrograms()) programs += (programs.empty() ? "" : ", ") + p.name;
  cmd->add_option("--program", o.program,
                  "built-in program (" + programs + ") or a .wgsl file (default: triangle for the triangle scene, "
                  "stress for cubes:N, pathtracer otherwise)")
      ->option_text("NAME|FILE.wgsl");
  cmd->add_option("--size", o.size, "image size WIDTHxHEIGHT")
      ->option_text("WxH")
      ->capture_default_str()
      ->check(checkWith(parseSize));
  // One argument, numbers separated by commas or spaces ("0,1,5,0,0,0,60" or "0 1 5 0 0 0 60"), so
  // the scene may follow it.
  cmd->add_option("--camera", o.camera,
                  "eye, target, [up,] vertical fov in degrees: ex,ey,ez,tx,ty,tz,fov or ex,ey,ez,tx,ty,tz,ux,uy,uz,fov "
                  "(commas or spaces, one argument; default: the scene's camera)")
      ->option_text("CAMERA")
      ->check(checkWith([](const std::string& text) { return parseCamera(text, Camera{}); }));
  cmd->add_option("--camera-path", o.cameraPath,
                  "keyframed cameras: a file of lines \"SECONDS CAMERA\" (CAMERA as --camera takes it), interpolated "
                  "linearly at each frame's time (--time, --frames) and held before the first key and after the last")
      ->option_text("FILE")
      ->excludes("--camera");
  cmd->add_option("--variant", o.variant,
                  "the glTF file's material variant (KHR_materials_variants) to render; `rtwave info SCENE` lists them")
      ->option_text("NAME");
  cmd->add_option("--time", o.time,
                  "seconds: the pose of the scene's glTF animations, all on one clock, held at their ends (default 0)")
      ->option_text("SECONDS")
      ->check(numberIn("--time"));
  cmd->add_option("--shutter", o.shutter,
                  "motion blur: each camera ray gets a time in [OPEN, CLOSE] seconds from the frame's time, and moving "
                  "instances and deforming meshes are met where they are then")
      ->option_text("OPEN:CLOSE")
      ->check(checkWith([](const std::string& text) { return rtwave::parseShutter(text); }));
  cmd->add_option("--animation", o.animation,
                  "play only this glTF animation (its name or index; `rtwave info SCENE` lists them; default: all)")
      ->option_text("NAME|INDEX");
  cmd->add_option("--aperture", o.aperture,
                  "thin-lens diameter for depth of field, in scene units (0: a pinhole; programs that call "
                  "rtCameraRayLens, such as pathtracer)")
      ->option_text("A")
      ->capture_default_str()
      ->check(numberIn("--aperture"));
  cmd->add_option("--focus-distance", o.focusDistance,
                  "distance from the eye to the plane in focus (default: to the camera's target)")
      ->option_text("F")
      ->check(numberIn("--focus-distance"));
  cmd->add_option("--max-depth", o.maxDepth, "rounds of TRACE + SHADE, 1..64 (default: the program's own)")
      ->option_text("D")
      ->check(numberIn("--max-depth"));
  cmd->add_option("--mode", o.mode, "how the stages are scheduled: wavefront (kernels handing rays on through buffers) or "
                                    "megakernel (one kernel per pixel, for A/B comparisons)")
      ->capture_default_str()
      ->check(CLI::IsMember({"wavefront", "megakernel"}));
  cmd->add_option("--sampler", o.sampler,
                  "what the programs' sample values (rtSample1D/2D) are: sobol (Owen-scrambled Sobol points, stratified) or "
                  "independent (a hash of pixel, sample and dimension: white noise)")
      ->capture_default_str()
      ->check(CLI::IsMember({"sobol", "independent"}));
  cmd->add_option("--light-sampler", o.lightSampler,
                  "how light samples choose among emissive triangles: tree (a light BVH, by what each part of it can send to the "
                  "shading point) or power (by power alone)")
      ->capture_default_str()
      ->check(CLI::IsMember({"tree", "power"}));
  cmd->add_option("--firefly-clamp", o.fireflyClamp,
                  "scale every contribution a program accumulates so that its largest channel is at most K: less noise from "
                  "rare bright paths, for the energy they lose (biased; 0: off)")
      ->option_text("K")
      ->capture_default_str()
      ->check(numberIn("--firefly-clamp"));
  cmd->add_option("--tlas", o.tlas, "how the GPU builds the TLAS every frame: ploc (clustering, the better tree) or lbvh "
                                    "(Morton sweep tree, for A/B comparisons)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ploc", "lbvh"}));
  cmd->add_option("--ray-state-mb", o.rayStateMb,
                  "most megabytes (10^6 bytes) of ray state (rays, sort orders, payloads) to keep; a frame that needs more is traced in tiles "
                  "(0: no bound but the device's buffer limits)")
      ->option_text("MB")
      ->capture_default_str()
      ->check(numberIn("--ray-state-mb"));
  cmd->add_option("--env", o.env,
                  "environment: R,G,B (uniform radiance, linear) or an equirectangular Radiance .hdr file (importance-"
                  "sampled); replaces the scene's sky and ambient (default: the scene's)")
      ->option_text("R,G,B|FILE.hdr")
      ->check(checkWith([](const std::string& text) { return isEnvColor(text) ? rtwave::parseEnvColor(text) : Vec3{}; }));
  cmd->add_option("--env-intensity", o.envIntensity, "multiplies the environment's radiance")
      ->option_text("K")
      ->capture_default_str()
      ->check(numberIn("--env-intensity"));
  cmd->add_option("--sun", o.sun, "off, or x,y,z[,r,g,b]: the direction towards the sun and its irradiance, linear "
                                  "(default: the scene's)")
      ->option_text("off|x,y,z[,r,g,b]")
      ->check(checkWith([](const std::string& text) { return rtwave::parseSun(text); }));
  cmd->add_option("--sun-angle", o.sunAngle,
                  "the sun disc's angular diameter in degrees, for soft shadows (0: a point; default: the scene's, 0.53)")
      ->option_text("DEG")
      ->check(numberIn("--sun-angle"));
  cmd->add_option("--gpu-timeout", o.gpuTimeout,
                  "seconds a frame's GPU work may run before rtwave reports the stage that did not finish and exits "
                  "(an endless loop in a user stage); 0: no limit")
      ->option_text("S")
      ->capture_default_str()
      ->check(numberIn("--gpu-timeout"));
  cmd->add_option("--adapter", o.adapter, "cpu, gpu or a substring of the adapter name (default: $RTWAVE_ADAPTER, "
                                          "else a GPU if present, else the CPU adapter)")
      ->option_text("cpu|gpu|NAME");
}

namespace {


}  // namespace

FrameSetup prepareFrame(const FrameOptions& o, StatusLine& status, const std::string* sourceOverride) {
  const auto [width, height] = parseSize(o.size);
  std::string source, file;
  uint32_t maxDepth = 0;  // the program's own (`// rtwave: max-depth N`, else kDefaultMaxDepth)
  if (sourceOverride != nullptr) {
    source = *sourceOverride;
    file = "aov.wgsl";
  } else {
    const std::string name = o.program.empty() ? defaultProgramFor(o.scene) : o.program;
    if (auto builtin = findBuiltinProgram(name)) {
      source = std::string(builtin->source);
      file = builtin->name + ".wgsl";
    } else if (name.size() > 5 && name.substr(name.size() - 5) == ".wgsl") {
      std::ifstream in(name);
      if (!in) throw Error("--program " + name + ": no such file");
      std::stringstream text;
      text << in.rdbuf();
      source = text.str();
      file = name;
    } else {
      std::string names;
      for (const BuiltinProgram& p : builtinPrograms()) names += (names.empty() ? "" : ", ") + p.name;
      throw Error("--program " + name + ": not a built-in program (" + names + ") nor a .wgsl file");
    }
    maxDepth = o.maxDepth;
  }
  gpu::DeviceOptions deviceOptions;
  deviceOptions.adapter = o.adapter;
  deviceOptions.gpuTimeoutSeconds = o.gpuTimeout;
  // Leave at once: the driver's threads may still be running the endless loop, and destructors and
  // exit handlers (lavapipe's among them) would wait for them.
  deviceOptions.onGpuTimeout = [](const std::string& message) {
    std::fflush(stdout);
    StatusLine::clear();
    std::fprintf(stderr, "rtwave: %s\n", message.c_str());
    std::_Exit(1);
  };
  status.set("opening the WebGPU device");
  FrameSetup s{gpu::Device::create(deviceOptions), {}, {}, nullptr, nullptr, file, {}, width, height, uint64_t{o.rayStateMb} * 1000000};
  status.set("loading " + o.scene);
  LoadWarnings warnings;
  s.scene = loadScene(o.scene, &warnings);
  if (!warnings.messages.empty()) StatusLine::clear();
  for (const std::string& w : warnings.messages) std::cerr << "rtwave: warning: " << w << "\n";
  if (!o.variant.empty()) s.scene.selectVariant(o.variant);
  if (!o.animation.empty()) s.scene.animation.select(o.animation);
  applyLighting(o, s.scene);
  requireSceneFits(s.scene, measureSceneFootprint(s.scene), s.device.limits(), s.device.adapterInfo().name());
  status.set("building the BVHs of " + std::to_string(s.scene.meshes.size()) + " meshes (" +
             std::to_string(s.scene.meshTriangleCount()) + " triangles)");
  BlasBuildSettings blasSettings;
  blasSettings.maxRecordBytes = s.device.limits().maxStorageBufferBindingSize;
  s.accel = buildSceneAccel(s.scene, blasSettings, parseTlasBuilder(o.tlas));
  if (!s.accel.notes.empty()) StatusLine::clear();
  for (const std::string& note : s.accel.notes) std::cerr << "rtwave: note: " << note << "\n";
  status.set("uploading the scene");
  s.gpuScene = std::make_unique<GpuScene>(s.device, s.scene, s.accel);
  if (!s.gpuScene->notes().empty()) StatusLine::clear();
  for (const std::string& note : s.gpuScene->notes()) std::cerr << "rtwave: note: " << note << "\n";
  status.set("compiling shaders for " + file + " (the first run compiles them; the driver caches them for later runs)");
  const ExecutionMode mode = o.mode == "megakernel" ? ExecutionMode::Megakernel : ExecutionMode::Wavefront;
  ProgramDesc desc{source, file, maxDepth, true, mode};
  desc.allowUserBindings = sourceOverride != nullptr;  // the tool fills @group(3) for its AOV program alone
  s.program = std::make_unique<WavefrontProgram>(s.device, desc);
  s.programSource = source;
  s.sampler = *parseSampler(o.sampler);
  s.lightSampler = *parseLightSampler(o.lightSampler);
  s.fireflyClamp = o.fireflyClamp;
  if (s.program->maxDepth() < s.program->minDepth()) {
    StatusLine::clear();
    std::cerr << "rtwave: warning: " << s.program->file() << ": --max-depth " << s.program->maxDepth() << " is below the "
              << s.program->minDepth() << " rounds its lighting needs (\"// rtwave: min-depth " << s.program->minDepth()
              << "\"): depth counts rounds, and round 0 traces the camera rays; the image will lack that light\n";
  }
  s.camera = parseCamera(o.camera, s.scene.camera);
  s.camera.aperture = o.aperture;
  s.camera.focusDistance = o.focusDistance;
  if (!o.cameraPath.empty()) s.cameraPath = loadCameraPath(o.cameraPath);
  s.cameraFollowsScene = o.camera.empty() && !s.cameraPath;
  if (!o.shutter.empty()) std::tie(s.shutterOpen, s.shutterClose) = rtwave::parseShutter(o.shutter);
  s.setTime(o.time);
  return s;
}

void FrameSetup::setTime(double seconds) {
  if (cameraPath) {
    Camera c = cameraPath->at(seconds);
    c.aperture = camera.aperture;
    c.focusDistance = camera.focusDistance;
    camera = c;
  }
  const SceneAnimation& a = scene.animation;
  if (!a.moves()) return;
  const ScenePose open = evaluatePose(a, seconds + shutterOpen);
  if (cameraFollowsScene) {  // the file's camera, where its node is at the frame's time
    Camera c = cameraAtPose(a, shutterOpen == 0 ? open : evaluatePose(a, seconds), scene.camera);
    c.aperture = camera.aperture;
    c.focusDistance = camera.focusDistance;
    camera = c;
  }
  if (shutterClose > shutterOpen)
    gpuScene->setMotion(scene, open, evaluatePose(a, seconds + shutterClose), seconds + shutterOpen, seconds + shutterClose);
  else
    gpuScene->setPose(scene, open);
}

void showStageProgress(Renderer& renderer, StatusLine& status, bool firstFrameOnly) {
  auto frames = std::make_shared<uint32_t>(0);
  renderer.setStageProgress(
      [&status, frames](const std::string& stage, uint32_t done, uint32_t total) {
        // The first frame is slow on a CPU adapter because the driver compiles each pipeline then
        // (lavapipe: once per machine; Mesa's shader cache keeps them, see README).
        const std::string why = *frames == 0 ? " (compiling shaders: first run; cached afterwards)" : "";
        if (done == total) ++*frames;
        status.setDetail("stage " + std::to_string(done) + "/" + std::to_string(total) + " done: " + stage + why);
      },
      firstFrameOnly ? std::numeric_limits<double>::infinity() : 1.0);
}
void renderFirstFrame(Renderer& renderer, const Camera& camera, StatusLine& status, const std::string& label) {
  showStageProgress(renderer, status, /*firstFrameOnly=*/true);
  status.set(label);
  renderer.renderFrame(camera);
  renderer.waitFrame();
}

}  // namespace rtwave::cli
