// One task among many (SPEC §12): which part of a job this process renders (--shard, or the index
// a batch system puts in the environment), what identifies the job in its outputs, and whether an
// output a previous run left is finished.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "frame_setup.h"
#include "rtwave/image/image_io.h"

namespace rtwave::cli {

// The exit code of a task that found all its work done and verified: distinct from success after
// rendering (0), errors (1) and wrong options (2), so that a scheduler's script can tell them apart.
inline constexpr int kExitNothingToDo = 3;

struct Shard {
  uint32_t index = 0, count = 1;  // 0-based
  std::string source;             // where the index came from, for the user; empty: no sharding
  [[nodiscard]] bool active() const { return !source.empty(); }
};

// --shard "K/N" (K from 0) or "N" (the index from the environment); throws CLI::ValidationError.
struct ShardOption {
  std::optional<uint32_t> index;
  uint32_t count = 1;
};
ShardOption parseShard(const std::string& text);

using GetEnv = std::function<const char*(const char*)>;
// The shard to render: --shard K/N; --shard N with the index from $SLURM_ARRAY_TASK_ID (counted from
// $SLURM_ARRAY_TASK_MIN in steps of $SLURM_ARRAY_TASK_STEP) or else $JOB_COMPLETION_INDEX; without
// --shard, a Slurm job array's own index and count. `option` empty: no --shard. Throws rtwave::Error
// for an index out of range, unreadable, or missing where --shard N needs one.
Shard resolveShard(const std::string& option, const GetEnv& getenv);

// A still's part: samples [first, first + count) of `spp`, the K-th of N near-equal ranges.
struct SampleRange {
  uint32_t first = 0, count = 0;
};
SampleRange sampleRange(uint32_t spp, const Shard& shard);
// A sequence's part: every N-th frame from the K-th (`frames` in order), so that parts take turns
// through the animation and finish together.
std::vector<int64_t> framesOfShard(const std::vector<int64_t>& frames, const Shard& shard);

// What makes a job's images: fields "rtwave.scene" (its name and a hash of its file and loaded
// content), "rtwave.camera", "rtwave.size", "rtwave.program" (name, depth, mode and a hash of the
// WGSL), "rtwave.options" (time, shutter, animation, variant, lighting), "rtwave.spp" (or the AOV) and
// "rtwave.display" (tone curve and exposure), and "rtwave.job", a hash of them all. Outputs carry
// them; merge compares them field by field.
// `scene` is sceneIdentity's (computed once: the CPU scene stays as loaded while frames are posed on
// the GPU); `output` says what each pixel holds: "64" (samples per pixel) or "aov depth".
ImageTags jobTags(const FrameOptions& options, const FrameSetup& setup, const std::string& scene, const std::string& output,
                  const DisplayTransform& display, double time);
// The scene's name and a hash of its file (what the loader read first) and of what was loaded from
// it and the files it names: geometry, textures, instances, lights, the environment.
std::string sceneIdentity(const std::string& name, const Scene& scene);
// The field `key` of `tags`; empty when absent.
std::string tagValue(const ImageTags& tags, const std::string& key);

// Whether `path` is a finished output of the job `tags` describes: whole, `width` x `height`, and
// (PNG and OpenEXR, which carry tags) the same "rtwave.job" and every field of `required` (a still
// part's sample range).
bool outputIsFinished(const std::string& path, uint32_t width, uint32_t height, const ImageTags& tags,
                      const ImageTags& required = {});

}  // namespace rtwave::cli
