#include "shard.h"

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "rtwave/error.h"

namespace rtwave::cli {

namespace {

std::optional<uint32_t> readIndex(const std::string& text) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return uint32_t(std::stoul(text));
}

// FNV-1a over 64-bit words: enough to tell jobs apart, fast over a scene's arrays.
struct Hasher {
  uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (; n >= 8; n -= 8, p += 8) {
      uint64_t w;
      std::memcpy(&w, p, 8);
      h = (h ^ w) * 0x100000001b3ull;
    }
    for (; n > 0; --n, ++p) h = (h ^ *p) * 0x100000001b3ull;
    h = (h ^ n) * 0x100000001b3ull;
  }
  template <typename T>
  void array(const std::vector<T>& v) {
    const uint64_t n = v.size();
    bytes(&n, sizeof n);
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  void text(const std::string& s) { bytes(s.data(), s.size()); }
  [[nodiscard]] std::string hex() const {
    char out[17];
    std::snprintf(out, sizeof out, "%016" PRIx64, h);
    return out;
  }
};

}  // namespace

std::string sceneIdentity(const std::string& name, const Scene& scene) {
  Hasher h;
  h.text(name);
  std::error_code ec;
  if (std::filesystem::is_regular_file(name, ec)) {
    std::ifstream in(name, std::ios::binary);
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    h.array(bytes);
  }
  for (const Mesh& m : scene.meshes) {
    h.array(m.positions);
    h.array(m.normals);
    h.array(m.uvs);
    h.array(m.colors);
    h.array(m.tangents);
    h.array(m.indices);
    h.array(m.triangleMaterial);
  }
  for (const Texture& t : scene.textures)
    if (!t.mips.empty()) h.array(t.mips[0].rgba);
  for (const Instance& i : scene.instances) {
    h.bytes(&i.objectToWorld, sizeof i.objectToWorld);
    const uint32_t words[3] = {i.mesh, i.customIndex, i.mask};
    h.bytes(words, sizeof words);
  }
  h.array(scene.environment.map.texels);
  h.bytes(&scene.environment.color, sizeof scene.environment.color);
  h.bytes(&scene.environment.intensity, sizeof scene.environment.intensity);
  const uint8_t sunOn = scene.sun.enabled ? 1 : 0;  // field by field: Sun has padding
  h.bytes(&sunOn, 1);
  h.bytes(&scene.sun.direction, sizeof scene.sun.direction);
  h.bytes(&scene.sun.color, sizeof scene.sun.color);
  h.bytes(&scene.sun.angularDiameterDegrees, sizeof scene.sun.angularDiameterDegrees);
  h.array(scene.lights);
  const uint64_t materials = scene.materials.size();
  h.bytes(&materials, sizeof materials);
  return std::filesystem::path(name).filename().string() + " " + h.hex();
}

ShardOption parseShard(const std::string& text) {
  const size_t slash = text.find('/');
  const std::optional<uint32_t> k = slash == std::string::npos ? std::nullopt : readIndex(text.substr(0, slash));
  const std::optional<uint32_t> n = readIndex(slash == std::string::npos ? text : text.substr(slash + 1));
  if ((slash != std::string::npos && !k) || !n || *n == 0)
    throw CLI::ValidationError("--shard", "\"" + text + "\" is not K/N (part K of N, from 0) nor N (parts; the index from the "
                                          "environment)");
  if (k && *k >= *n)
    throw CLI::ValidationError("--shard", "part " + std::to_string(*k) + " of " + std::to_string(*n) + " does not exist: K counts "
                                          "from 0 to N-1");
  return {k, *n};
}

Shard resolveShard(const std::string& option, const GetEnv& getenv) {
  const auto env = [&](const char* name) -> std::optional<std::string> {
    const char* v = getenv(name);
    if (v == nullptr || *v == '\0') return std::nullopt;
    return std::string(v);
  };
  const auto number = [&](const char* name) -> std::optional<uint32_t> {
    const std::optional<std::string> v = env(name);
    if (!v) return std::nullopt;
    if (const std::optional<uint32_t> n = readIndex(*v)) return n;
    throw Error(std::string("$") + name + " is \"" + *v + "\", not a whole number");
  };
  // A Slurm array task's place among the array's: its id counted from the array's first in steps.
  const auto slurmIndex = [&]() -> std::optional<uint32_t> {
    const std::optional<uint32_t> id = number("SLURM_ARRAY_TASK_ID");
    if (!id) return std::nullopt;
    const uint32_t first = number("SLURM_ARRAY_TASK_MIN").value_or(0), step = std::max(1u, number("SLURM_ARRAY_TASK_STEP").value_or(1));
    if (*id < first || (*id - first) % step != 0)
      throw Error("$SLURM_ARRAY_TASK_ID " + std::to_string(*id) + " is not in the array from $SLURM_ARRAY_TASK_MIN " +
                  std::to_string(first) + " in steps of " + std::to_string(step));
    return (*id - first) / step;
  };
  const auto checked = [](Shard s) {
    if (s.index >= s.count)
      throw Error(s.source + " gives part " + std::to_string(s.index) + " of " + std::to_string(s.count) +
                  ", which does not exist (parts count from 0)");
    return s;
  };
  if (!option.empty()) {
    const ShardOption o = parseShard(option);
    if (o.index) return {*o.index, o.count, "--shard"};
    if (const std::optional<uint32_t> k = slurmIndex()) {
      const std::optional<uint32_t> n = number("SLURM_ARRAY_TASK_COUNT");
      if (n && *n != o.count)
        throw Error("--shard " + option + " says " + std::to_string(o.count) + " parts, but $SLURM_ARRAY_TASK_COUNT is " +
                    std::to_string(*n));
      return checked({*k, o.count, "$SLURM_ARRAY_TASK_ID of --shard " + option});
    }
    if (const std::optional<uint32_t> k = number("JOB_COMPLETION_INDEX")) return checked({*k, o.count, "$JOB_COMPLETION_INDEX of --shard " + option});
    throw Error("--shard " + option + " takes the part's index from $SLURM_ARRAY_TASK_ID or $JOB_COMPLETION_INDEX, and neither is "
                "set: give --shard K/" + option);
  }
  if (const std::optional<uint32_t> k = slurmIndex()) {
    if (const std::optional<uint32_t> n = number("SLURM_ARRAY_TASK_COUNT"))
      return checked({*k, *n, "$SLURM_ARRAY_TASK_ID and $SLURM_ARRAY_TASK_COUNT"});
  }
  return {};
}

SampleRange sampleRange(uint32_t spp, const Shard& shard) {
  const auto at = [&](uint64_t k) { return uint32_t(uint64_t(spp) * k / shard.count); };
  return {at(shard.index), at(shard.index + 1) - at(shard.index)};
}

std::vector<int64_t> framesOfShard(const std::vector<int64_t>& frames, const Shard& shard) {
  std::vector<int64_t> out;
  for (size_t i = shard.index; i < frames.size(); i += shard.count) out.push_back(frames[i]);
  return out;
}

ImageTags jobTags(const FrameOptions& o, const FrameSetup& s, const std::string& scene, const std::string& output,
                  const DisplayTransform& display, double time) {
  Hasher program;
  program.text(s.programSource);
  std::string options = "time " + formatFloat(float(time)) + ", sampler " + o.sampler;
  if (o.lightSampler != "tree") options += ", light-sampler " + o.lightSampler;
  if (!o.shutter.empty()) options += ", shutter " + o.shutter;
  if (!o.animation.empty()) options += ", animation " + o.animation;
  if (!o.variant.empty()) options += ", variant " + o.variant;
  if (!o.env.empty()) options += ", env " + o.env;
  if (o.envIntensity != 1.0f) options += ", env-intensity " + formatFloat(o.envIntensity);
  if (!o.sun.empty()) options += ", sun " + o.sun;
  if (o.fireflyClamp > 0) options += ", firefly-clamp " + formatFloat(o.fireflyClamp);
  if (o.sunAngle >= 0) options += ", sun-angle " + formatFloat(o.sunAngle);
  ImageTags tags = {
      {"rtwave.scene", scene},
      {"rtwave.camera", cameraOption(s.camera) + ", aperture " + formatFloat(s.camera.aperture) + ", focus " +
                            formatFloat(s.camera.focusDistance)},
      {"rtwave.size", std::to_string(s.width) + "x" + std::to_string(s.height)},
      {"rtwave.program", s.program->file() + " " + program.hex() + ", depth " + std::to_string(s.program->maxDepth()) + ", " + o.mode},
      {"rtwave.options", options},
      {"rtwave.spp", output},
      {"rtwave.display", std::string(tonemapName(display.tonemap)) + ", exposure " + formatFloat(display.exposureEv)},
  };
  Hasher all;
  for (const auto& [key, value] : tags) all.text(key + "=" + value + "\n");
  tags.emplace_back("rtwave.job", all.hex());
  return tags;
}

std::string tagValue(const ImageTags& tags, const std::string& key) {
  for (const auto& [k, v] : tags)
    if (k == key) return v;
  return {};
}

bool outputIsFinished(const std::string& path, uint32_t width, uint32_t height, const ImageTags& tags,
                      const ImageTags& required) {
  const std::optional<ImageFileInfo> info = readImageFileInfo(path);
  if (!info || !info->complete || info->width != width || info->height != height) return false;
  const ImageKind kind = imageKind(path);
  if (kind != ImageKind::Png && kind != ImageKind::Exr) return true;
  if (tagValue(info->tags, "rtwave.job") != tagValue(tags, "rtwave.job")) return false;
  for (const auto& [key, value] : required)
    if (tagValue(info->tags, key) != value) return false;
  return true;
}

}  // namespace rtwave::cli
