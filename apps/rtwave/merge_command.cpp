// rtwave merge PARTS... -o OUT: adds the exact sums of a still's parts (render --shard) into the
// image one render of all their samples makes, bit for bit (SPEC §12).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "frame_setup.h"
#include "shard.h"

namespace rtwave::cli {

namespace {

struct MergeOptions {
  std::vector<std::string> parts;
  std::string output = "merged.png";
};

// The fields every part of one job has alike, in the order jobTags writes them.
constexpr const char* kJobFields[] = {"rtwave.scene", "rtwave.camera", "rtwave.size", "rtwave.program",
                                      "rtwave.options", "rtwave.spp", "rtwave.display"};

// A part as its header describes it; its sums are read when they are added, one part at a time, so
// that merging 16 parts of a 4K image holds two images of sums, not 17.
struct Part {
  std::string path;
  ImageTags tags;
  uint32_t width = 0, height = 0, firstSample = 0, samples = 0;
};

// A header attribute holding a count: digits, at most 2^32 - 1.
uint32_t countAttribute(const Part& p, const char* key) {
  const std::string v = tagValue(p.tags, key);
  if (v.empty() || v.size() > 10 || v.find_first_not_of("0123456789") != std::string::npos || std::stoull(v) > UINT32_MAX)
    throw Error(p.path + ": not a part of an image rendered in parts: its " + key + " attribute is \"" + v + "\"");
  return uint32_t(std::stoull(v));
}

Part readPartHeader(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such file");
  const std::optional<ImageFileInfo> info = readImageFileInfo(path);
  if (!info || imageKind(path) != ImageKind::Exr || !info->complete)
    throw Error(path + ": not a part of an image rendered in parts: " +
                (!info || imageKind(path) != ImageKind::Exr ? "not an OpenEXR file" : "the file is truncated"));
  Part p{path, info->tags, info->width, info->height, 0, 0};
  p.firstSample = countAttribute(p, "rtwave.firstSample");
  p.samples = countAttribute(p, "rtwave.samples");
  return p;
}

std::string sampleSpan(uint64_t first, uint64_t end) {
  return end == first + 1 ? "sample " + std::to_string(first) : "samples " + std::to_string(first) + ".." + std::to_string(end - 1);
}

// "agx, exposure 1.5", as jobTags writes the display transform.
DisplayTransform parseDisplay(const std::string& text, const std::string& part) {
  const size_t comma = text.find(", exposure ");
  const std::optional<Tonemap> tonemap = parseTonemap(text.substr(0, comma));
  try {
    if (tonemap && comma != std::string::npos) return {*tonemap, std::stof(text.substr(comma + 11))};
  } catch (const std::exception&) {
  }
  throw Error(part + ": its rtwave.display attribute is not a tone curve and exposure: \"" + text + "\"");
}

int runMerge(const MergeOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Part> parts;
  for (const std::string& path : o.parts) parts.push_back(readPartHeader(path));
  const Part& first = parts.front();
  for (const char* field : kJobFields)
    if (tagValue(first.tags, field).empty())
      throw Error(first.path + ": not a part of a still made by rtwave render --shard: it has no " + field + " attribute");
  for (const Part& p : parts)
    for (const char* field : kJobFields)
      if (tagValue(p.tags, field) != tagValue(first.tags, field))
        throw Error(p.path + ": another job than " + first.path + "'s: its " + std::string(field).substr(7) + " is \"" +
                    tagValue(p.tags, field) + "\", not \"" + tagValue(first.tags, field) + "\"");
  const uint64_t spp = countAttribute(first, "rtwave.spp");

  // The parts' sample ranges must tile 0..spp-1: no sample missing, none twice.
  std::vector<const Part*> bySample;
  for (const Part& p : parts) bySample.push_back(&p);
  std::stable_sort(bySample.begin(), bySample.end(), [](const Part* a, const Part* b) { return a->firstSample < b->firstSample; });
  uint64_t next = 0;
  const Part* previous = nullptr;
  for (const Part* p : bySample) {
    const uint64_t begin = p->firstSample, end = begin + p->samples;
    if (begin > next) throw Error(sampleSpan(next, begin) + " of the job's " + std::to_string(spp) + " are in no part given");
    if (begin < next && p->samples > 0)
      throw Error(p->path + " and " + previous->path + " both hold " + sampleSpan(begin, std::min(next, end)) +
                  ": give each part once");
    if (end > spp) throw Error(p->path + " holds " + sampleSpan(begin, end) + ", past the job's " + std::to_string(spp));
    if (p->samples > 0) previous = p;
    next = std::max(next, end);
  }
  if (next < spp) throw Error(sampleSpan(next, spp) + " of the job's " + std::to_string(spp) + " are in no part given");

  PixelSums total{first.width, first.height, 0, uint32_t(spp), {}};
  for (const Part& p : parts) {
    PixelSums sums = readSumsExr(p.path, nullptr);
    if (sums.firstSample != p.firstSample || sums.samples != p.samples || sums.width != total.width || sums.height != total.height)
      throw Error(p.path + ": changed while it was merged");
    if (total.words.empty())
      total.words = std::move(sums.words);
    else
      addSums(total.words, sums.words);
  }
  ImageTags tags;
  for (const char* field : kJobFields) tags.emplace_back(field, tagValue(first.tags, field));
  tags.emplace_back("rtwave.job", tagValue(first.tags, "rtwave.job"));
  const DisplayTransform display = parseDisplay(tagValue(first.tags, "rtwave.display"), first.path);
  writeImage(o.output, total.width, total.height, meanRadiance(total), 3,
             [&](const std::vector<float>& v) { return toDisplayRgba8(v, display); }, tags);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "wrote " << o.output << " (" << total.width << "x" << total.height << ", " << spp << " spp from " << parts.size()
            << " parts, " << std::fixed << std::setprecision(2) << seconds << " s)" << std::endl;
  return 0;
}

}  // namespace

Command addMergeCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "merge", "Add the parts of a still (render --shard K/N -o part.exr) into the image one render of all their samples makes, bit for bit");
  auto o = std::make_shared<MergeOptions>();
  cmd->add_option("parts", o->parts, "the parts' .exr files, in any order: together they must hold each sample once")
      ->required()
      ->option_text("PART.exr...");
  cmd->add_option("-o,--output", o->output,
                  ".png or .jpg (tone-mapped as the parts were rendered, sRGB-encoded), or .pfm / .exr (the mean radiance)")
      ->option_text("FILE")
      ->capture_default_str()
      ->check(checkWith(imageKind));
  return {cmd, [o] { return runMerge(*o); }};
}

}  // namespace rtwave::cli
