#include "rtwave/trace/wavefront.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

#include "gpu/commands.h"
#include "rtwave/gpu/pipeline.h"
#include "rtwave/gpu/shader.h"
#include "rtwave/error.h"
#include "rtwave_wgsl.h"
#include "trace/module_source.h"
#include "trace/program_checks.h"

namespace rtwave {

namespace {

constexpr uint32_t kGroupSize = 64;             // RT_GROUP_SIZE
constexpr uint64_t kProbeBytes = uint64_t{1} << 24;  // payload-stride probe binding
constexpr uint64_t kOrderBytesPerSlot = 8;  // the ray sorts' two orders (RT_TRACE_ORDER, rtShadeOrder) in rtCounters

constexpr const char* kIdentityResolve =
    "// rtwave: the identity resolve, used when the program declares none.\n"
    "fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f {\n"
    "  return vec4f(radiance, 1.0);\n"
    "}\n";

std::array<uint32_t, 2> grid(uint32_t threads, uint32_t maxPerDimension) {
  const uint32_t groups = gpu::groupsFor(threads, kGroupSize);
  const uint32_t x = std::max(1u, std::min(groups, maxPerDimension));
  return {groups == 0 ? 0 : x, groups == 0 ? 1 : gpu::groupsFor(groups, x)};
}

}  // namespace

std::optional<Sampler> parseSampler(std::string_view name) {
  if (name == "sobol") return Sampler::Sobol;
  if (name == "independent") return Sampler::Independent;
  return std::nullopt;
}

std::optional<LightSampler> parseLightSampler(std::string_view name) {
  if (name == "tree") return LightSampler::Tree;
  if (name == "power") return LightSampler::Power;
  return std::nullopt;
}

WavefrontProgram::WavefrontProgram(const gpu::Device& device, const ProgramDesc& desc)
    : file_(desc.file), mode_(desc.mode), maxDepth_(desc.maxDepth) {
  using namespace gpu;
  const ProgramDirectives directives = readDirectives(desc.source, desc.file);
  if (maxDepth_ == 0) maxDepth_ = directives.maxDepth.value_or(kDefaultMaxDepth);
  minDepth_ = directives.minDepth.value_or(0);
  if (maxDepth_ > kMaxProgramDepth)
    throw Error(desc.file + ": maxDepth " + std::to_string(maxDepth_) + " is over rtwave's limit of " + std::to_string(kMaxProgramDepth));
  const ProgramText program(desc.source, desc.file);
  for (const char* required : {"raygen", "closesthit", "miss"})
    if (!program.declaresFunction(required))
      throw Error(desc.file + ": the program must declare fn " + std::string(required) + " (see README: user stages)");
  const WgslDeclaration* payload = program.find("Payload");
  if (payload == nullptr || payload->kind != WgslDeclaration::Kind::Struct)
    throw Error(desc.file + ": the program must declare struct Payload (the data each ray carries)");
  checkStageSignatures(program);
  checkStageRules(program);
  userBindings_ = parseUserBindings(program, device.limits(), desc.allowUserBindings);

  std::vector<ModulePart> parts = {{"rtwave/rt_scene.wgsl", wgsl::rt_scene},
                                   {"rtwave/rt_materials.wgsl", wgsl::rt_materials},
                                   {"rtwave/rt_microfacet.wgsl", wgsl::rt_microfacet},
                                   {"rtwave/rt_stages.wgsl", wgsl::rt_stages},
                                   {"rtwave/rt_sampling.wgsl", wgsl::rt_sampling},
                                   {"rtwave/rt_lights.wgsl", wgsl::rt_lights}};
  if (mode_ == ExecutionMode::Wavefront) parts.push_back({"rtwave/wavefront.wgsl", wgsl::wavefront});
  else parts.push_back({"rtwave/megakernel.wgsl", wgsl::megakernel});
  rejectRedeclarations(program, parts);
  hasResolve_ = program.declaresFunction("resolve");
  if (!hasResolve_) parts.push_back({"rtwave/identity_resolve.wgsl", kIdentityResolve});
  const ModuleSource source(desc.source, desc.file, std::move(parts));
  module_ = createShaderModule(device, source.text(), desc.file, source.mapper());

  const BufferSlot group0[] = {{0, WGPUBufferBindingType_Uniform, true, sizeof(WavefrontParams)},
                               {1, WGPUBufferBindingType_Storage},
                               {2, WGPUBufferBindingType_Storage},
                               {3, WGPUBufferBindingType_Storage},
                               {4, WGPUBufferBindingType_Storage}};
  group0_ = createBindGroupLayout(device, group0, "rtwave ray state (group 0)");
  scene_ = GpuScene::createLayout(device);
  const BufferSlot args[] = {{0, WGPUBufferBindingType_Storage}};
  args_ = createBindGroupLayout(device, args, "rtwave indirect arguments (group 2)");
  empty_ = createBindGroupLayout(device, {}, "rtwave empty group 2");
  std::vector<BufferSlot> user;
  for (const UserBinding& b : userBindings_) user.push_back({b.binding, b.type});
  user_ = createBindGroupLayout(device, user, "user bindings (group 3)");

  // Payload stride, from the compiler itself: arrayLength over a binding of known size.
  {
    const WGPUBindGroupLayout probeLayouts[] = {group0_.get()};
    ComputePipelineHandle probe = createComputePipeline(device, module_.get(), "rtProbePayloadStride", probeLayouts,
                                                        "payload stride probe");
    Buffer params = Buffer::create(device, sizeof(WavefrontParams), WGPUBufferUsage_Uniform, "probe params");
    Buffer rays = Buffer::create(device, kRayStateBytes, WGPUBufferUsage_Storage, "probe rays");
    Buffer payloads = Buffer::create(device, kProbeBytes, WGPUBufferUsage_Storage, "probe payloads");
    Buffer counters = Buffer::create(device, kCounterWords * 4, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc, "probe counters");
    Buffer frame = Buffer::create(device, kFrameWordsPerPixel * 4, WGPUBufferUsage_Storage, "probe frame");
    const BufferBinding bindings[] = {{0, params.get(), 0, sizeof(WavefrontParams)}, {1, rays.get()}, {2, payloads.get()},
                                      {3, counters.get()}, {4, frame.get()}};
    BindGroupHandle group = createBindGroup(device, group0_.get(), bindings, "probe");
    CommandEncoder encoder(device, "payload stride probe");
    {
      ComputePass pass(encoder.get(), "payload stride probe");
      pass.pipeline(probe.get()).bindGroup(0, group.get(), {0}).dispatch(1);
    }
    device.submit(encoder.finish());
    const uint32_t count = readArray<uint32_t>(device, counters, 1)[0];
    if (count == 0 || kProbeBytes / count > kMaxPayloadBytes) {
      const uint64_t approx = count == 0 ? kProbeBytes : kProbeBytes / count;
      throw Error(desc.file + ":" + std::to_string(positionOf(desc.source, program.tokens[payload->nameToken].pos).line) +
                  ": struct Payload takes about " + std::to_string(approx) + " bytes per ray, over rtwave's limit of " +
                  std::to_string(kMaxPayloadBytes) +
                  " (larger payloads take minutes to compile on lavapipe); keep bulky per-pixel data in a @group(3) "
                  "buffer indexed by rtLaunchId()");
    }
    // The stride s is the multiple of 4 with floor(kProbeBytes / s) == count; unique for s <= kMaxPayloadBytes.
    uint32_t stride = uint32_t((kProbeBytes / (count + 1) + 4) & ~uint64_t{3});
    while (kProbeBytes / stride > count) stride += 4;
    payloadStride_ = stride;
  }

  const WGPUBindGroupLayout stageLayouts[] = {group0_.get(), scene_.get(), empty_.get(), user_.get()};
  // PREP sees neither the scene nor the user's bindings: its layout stays within 8 storage buffers
  // per stage however many the other stages use.
  const WGPUBindGroupLayout prepLayouts[] = {group0_.get(), empty_.get(), args_.get()};
  const OverrideConstant constants[] = {{"RT_ORDERED", desc.orderedTraversal ? 1.0 : 0.0}};
  if (mode_ == ExecutionMode::Wavefront) {
    generate_ = createComputePipeline(device, module_.get(), "rtGenerate", stageLayouts, "GENERATE", constants);
    prep_ = createComputePipeline(device, module_.get(), "rtPrep", prepLayouts, "PREP", constants);
    auto sortStage = [&](const char* entry) { return createComputePipeline(device, module_.get(), entry, stageLayouts, entry, constants); };
    sortForTraceCount_ = sortStage("rtSortForTraceCount");
    sortForTraceScatter_ = sortStage("rtSortForTraceScatter");
    sortForShadeCount_ = sortStage("rtSortForShadeCount");
    sortForShadeScatter_ = sortStage("rtSortForShadeScatter");
    sortPrefix_ = sortStage("rtSortPrefix");
    tracePaths_ = createComputePipeline(device, module_.get(), "rtTracePaths", stageLayouts, "TRACE (path rays)", constants);
    traceShadows_ = createComputePipeline(device, module_.get(), "rtTraceShadows", stageLayouts, "TRACE (shadow rays)", constants);
    shade_ = createComputePipeline(device, module_.get(), "rtShade", stageLayouts, "SHADE", constants);
  } else {
    megakernel_ = createComputePipeline(device, module_.get(), "rtMegakernel", stageLayouts, "MEGAKERNEL", constants);
  }
  resolve_ = createComputePipeline(device, module_.get(), "rtResolve", stageLayouts, "RESOLVE", constants);
}

Renderer::Renderer(const gpu::Device& device, const WavefrontProgram& program, GpuScene& scene,
                   const RenderTargetDesc& target)
    : device_(device), program_(program), scene_(scene), target_(target) {
  using namespace gpu;
  if (target.width == 0 || target.height == 0) throw Error("render target: width and height must be positive");
  const uint64_t pixels = uint64_t(target.width) * target.height;
  if (pixels > 0xFFFFFFFFull / 2) throw Error("render target: too many pixels");
  const uint32_t rpp = std::max(1u, target.raysPerPixel);
  const uint64_t binding = target.maxBindingBytes ? std::min<uint64_t>(target.maxBindingBytes, device.limits().maxStorageBufferBindingSize)
                                                  : device.limits().maxStorageBufferBindingSize;
  const uint64_t maxBuffer = device.limits().maxBufferSize;
  const uint64_t limit = std::min(binding, maxBuffer);
  // Bytes per pixel of each binding (the rays', the payloads', the frame's), and of the ray state in
  // all, which also counts the ray sorts' orders. The megakernel keeps its rays in registers: only
  // the frame is per pixel.
  const bool wavefront = program.mode() == ExecutionMode::Wavefront;
  const uint64_t raysPerPixel = uint64_t{2} * rpp * kRayStateBytes;
  const uint64_t payloadsPerPixel = uint64_t{2} * rpp * program.payloadStride();
  const uint64_t framePerPixel = uint64_t{kFrameWordsPerPixel} * 4;
  const uint64_t perPixel = wavefront ? std::max({raysPerPixel, payloadsPerPixel, framePerPixel}) : framePerPixel;
  uint64_t tile = std::min<uint64_t>(pixels, limit / perPixel);
  if (wavefront && target.maxRayStateBytes > 0)
    tile = std::min<uint64_t>(tile, target.maxRayStateBytes / (raysPerPixel + payloadsPerPixel + kOrderBytesPerSlot * rpp));
  if (tile < pixels) tile = tile / kGroupSize * kGroupSize;
  if (tile == 0)
    throw Error("render target: one tile of 64 pixels needs more than the binding limit of " + std::to_string(limit) + " bytes" +
                (target.maxRayStateBytes > 0 ? " or the ray-state bound of " + std::to_string(target.maxRayStateBytes) + " bytes" : ""));
  tilePixels_ = uint32_t(tile);
  capacity_ = wavefront ? tilePixels_ * rpp : 1;
  paramStride_ = std::max<uint32_t>(sizeof(WavefrontParams), device.limits().minUniformBufferOffsetAlignment);

  rays_ = Buffer::create(device, uint64_t{2} * capacity_ * kRayStateBytes, WGPUBufferUsage_Storage | WGPUBufferUsage_CopySrc, "rays A/B");
  payloads_ = Buffer::create(device, uint64_t{2} * capacity_ * program.payloadStride(), WGPUBufferUsage_Storage, "payloads A/B");
  // The counter words, then the ray sorts' counts and cursors and the two orders of path rays.
  counters_ = Buffer::create(device, (uint64_t{kCounterWords} + 2 * kSortBins + (wavefront ? kOrderBytesPerSlot / 4 * capacity_ : 0)) * 4,
                             WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst | WGPUBufferUsage_CopySrc,
                             "ray counters");
  indirect_ = Buffer::create(device, 48, WGPUBufferUsage_Storage | WGPUBufferUsage_Indirect, "indirect arguments");
  const uint32_t tileCount = uint32_t((pixels + tilePixels_ - 1) / tilePixels_);
  const uint32_t entriesPerTile = program.maxDepth() + 2;  // GENERATE (or MEGAKERNEL), each round, RESOLVE
  params_ = Buffer::create(device, uint64_t{paramStride_} * entriesPerTile * tileCount,
                           WGPUBufferUsage_Uniform | WGPUBufferUsage_CopyDst, "per-pass parameter ring");
  for (uint32_t t = 0; t < tileCount; ++t) {
    Tile tileState;
    tileState.first = t * tilePixels_;
    tileState.pixels = uint32_t(std::min<uint64_t>(tilePixels_, pixels - tileState.first));
    tileState.frame = Buffer::create(device, uint64_t{tileState.pixels} * kFrameWordsPerPixel * 4,
                                     WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst | WGPUBufferUsage_CopySrc, "frame tile");
    const BufferBinding bindings[] = {{0, params_.get(), 0, sizeof(WavefrontParams)}, {1, rays_.get()}, {2, payloads_.get()},
                                      {3, counters_.get()}, {4, tileState.frame.get()}};
    tileState.group0 = createBindGroup(device, program.group0_.get(), bindings, "ray state (group 0)");
    tiles_.push_back(std::move(tileState));
  }
  const BufferBinding args[] = {{0, indirect_.get()}};
  argsGroup_ = createBindGroup(device, program.args_.get(), args, "indirect arguments (group 2)");
  emptyGroup_ = createBindGroup(device, program.empty_.get(), {}, "empty group 2");
  userBuffers_.resize(program.userBindings().size());
  userBytesPerPixel_.assign(program.userBindings().size(), 0);
  if (program.userBindings().empty()) rebuildUserGroup();

  if (scene.deforms()) passNames_.insert(passNames_.end(), {"DEFORM", "BLAS refit"});
  passNames_.push_back("TLAS build");
  for (uint32_t t = 0; t < tileCount; ++t) {
    const std::string suffix = tileCount > 1 ? " (tile " + std::to_string(t) + ")" : "";
    if (!wavefront) {
      passNames_.push_back("MEGAKERNEL" + suffix);
    } else {
      passNames_.push_back("GENERATE" + suffix);
      for (uint32_t b = 0; b < program.maxDepth(); ++b)
        for (const char* stage : {"PREP", "TRACE", "SHADE"}) passNames_.push_back(std::string(stage) + " " + std::to_string(b) + suffix);
    }
    passNames_.push_back("RESOLVE" + suffix);
  }
  timer_ = std::make_unique<PassTimer>(device, uint32_t(passNames_.size()));
}

void Renderer::setUserBuffer(uint32_t binding, WGPUBuffer buffer, uint64_t offset, uint64_t size) {
  assignUserBuffer({binding, buffer, offset, size}, 0);
}

void Renderer::setUserBufferPerPixel(uint32_t binding, WGPUBuffer buffer, uint32_t bytesPerPixel) {
  const std::string what = "setUserBufferPerPixel: " + std::to_string(bytesPerPixel) + " bytes per pixel";
  if (bytesPerPixel == 0 || bytesPerPixel % 4 != 0) throw Error(what + ": storage bindings come in multiples of 4 bytes");
  if (uint64_t(tilePixels_) * bytesPerPixel > device_.limits().maxStorageBufferBindingSize)
    throw Error(what + " of a " + std::to_string(tilePixels_) + "-pixel tile exceed the device's maxStorageBufferBindingSize");
  // Tile t starts at byte t * tilePixels * bytesPerPixel, which must be a legal binding offset.
  if (tiles_.size() > 1 && uint64_t(tilePixels_) * bytesPerPixel % device_.limits().minStorageBufferOffsetAlignment != 0)
    throw Error(what + " of " + std::to_string(tilePixels_) + "-pixel tiles do not start at multiples of the device's "
                "minStorageBufferOffsetAlignment (" + std::to_string(device_.limits().minStorageBufferOffsetAlignment) + ")");
  assignUserBuffer({binding, buffer, 0, WGPU_WHOLE_SIZE}, bytesPerPixel);
}

void Renderer::assignUserBuffer(const gpu::BufferBinding& b, uint32_t bytesPerPixel) {
  const auto& decls = program_.userBindings();
  for (size_t i = 0; i < decls.size(); ++i) {
    if (decls[i].binding != b.binding) continue;
    userBuffers_[i] = b;
    userBytesPerPixel_[i] = bytesPerPixel;
    if (std::all_of(userBuffers_.begin(), userBuffers_.end(), [](const auto& u) { return u.buffer != nullptr; }))
      rebuildUserGroup();
    return;
  }
  throw Error("setUserBuffer: the program declares no @group(3) @binding(" + std::to_string(b.binding) + ")");
}

void Renderer::rebuildUserGroup() {
  userGroups_.clear();
  const bool perTile = std::any_of(userBytesPerPixel_.begin(), userBytesPerPixel_.end(), [](uint32_t b) { return b > 0; });
  for (size_t t = 0; t < (perTile ? tiles_.size() : 1); ++t) {
    std::vector<gpu::BufferBinding> bindings = userBuffers_;
    for (size_t i = 0; i < bindings.size(); ++i)
      if (userBytesPerPixel_[i] > 0) {  // aligned: setUserBufferPerPixel checked it
        bindings[i].offset = uint64_t(tiles_[t].first) * userBytesPerPixel_[i];
        bindings[i].size = uint64_t(tiles_[t].pixels) * userBytesPerPixel_[i];
      }
    userGroups_.push_back(gpu::createBindGroup(device_, program_.user_.get(), bindings, "user bindings (group 3)"));
  }
}

void Renderer::renderFrame(const Camera& camera) {
  using namespace gpu;
  if (userGroups_.empty()) {
    std::string missing;
    for (size_t i = 0; i < userBuffers_.size(); ++i)
      if (userBuffers_[i].buffer == nullptr) missing += " " + program_.userBindings()[i].name;
    throw Error("renderFrame: @group(3) bindings without a buffer:" + missing);
  }
  const bool reset = samples_ == 0;
  ++samples_;
  const CameraBasis basis = cameraBasis(camera);
  WavefrontParams base{};
  base.launchSize[0] = target_.width;
  base.launchSize[1] = target_.height;
  base.rayCapacity = capacity_;
  base.maxDepth = program_.maxDepth();
  base.sampleIndex = firstSample_ + samples_ - 1;
  base.samples = samples_;
  base.sampler = uint32_t(target_.sampler);
  base.fireflyClamp = target_.fireflyClamp;
  base.lightSampler = uint32_t(target_.lightSampler);
  std::memcpy(base.cameraEye, &camera.eye, 12);
  std::memcpy(base.cameraForward, &basis.forward, 12);
  std::memcpy(base.cameraRight, &basis.right, 12);
  std::memcpy(base.cameraUp, &basis.up, 12);
  base.cameraTanHalfFov = basis.tanHalfFov;
  base.cameraLensRadius = std::max(0.0f, camera.aperture * 0.5f);
  base.cameraFocusDistance = camera.focusDistance > 0 ? camera.focusDistance : length(camera.target - camera.eye);
  base.cameraAspect = float(target_.width) / float(target_.height);

  const uint32_t entriesPerTile = program_.maxDepth() + 2;
  std::vector<std::byte> ring(params_.size());
  for (size_t t = 0; t < tiles_.size(); ++t) {
    for (uint32_t e = 0; e < entriesPerTile; ++e) {
      WavefrontParams p = base;
      p.tileFirst = tiles_[t].first;
      p.tilePixels = tiles_[t].pixels;
      const uint32_t bounce = e == 0 ? 0 : std::min(e - 1, program_.maxDepth() - 1);
      p.bounce = bounce;
      p.current = bounce % 2;
      std::memcpy(ring.data() + (t * entriesPerTile + e) * paramStride_, &p, sizeof p);
    }
  }
  upload(device_, params_, ring);

  const uint32_t maxX = device_.limits().maxComputeWorkgroupsPerDimension;
  uint32_t timed = 0;
  // The first frame is cut into one submit per stage, each waited for before the next is recorded
  // (see renderFrame's contract); `cut` ends one. Recording waits too: lavapipe may block an API call
  // (creating a pipeline) while its queue runs a shader that never ends, so nothing is recorded
  // behind a stage that has not finished.
  waitFrame();
  const bool checked = frameIndex_ == 0 || (stageProgress_ && lastFrameSeconds_ > stagedAfterSeconds_);
  frameStart_ = std::chrono::steady_clock::now();
  // Stages a checked frame is cut into: the TLAS build, per tile GENERATE + TRACE and SHADE per round
  // (or MEGAKERNEL) and RESOLVE.
  const uint32_t perTile = program_.mode() == ExecutionMode::Megakernel ? 2 : 2 + 2 * program_.maxDepth();
  const uint32_t stagesTotal = (scene_.deforms() ? 2 : 1) + uint32_t(tiles_.size()) * perTile;
  uint32_t stagesDone = 0;
  CommandEncoder encoder(device_, "rtwave frame");
  auto cut = [&](const std::string& stage) {
    if (!checked) return;
    device_.submit(encoder.finish());
    pending_ = PendingWork{stage, device_.submittedWorkDone(), ++stagesDone, stagesTotal};
    waitFrame();
    encoder = CommandEncoder(device_, "rtwave frame");
  };
  if (scene_.deforms()) {
    const WGPUPassTimestampWrites* deform = timer_->pass(timed++);
    scene_.recordDeformation(encoder.get(), deform, timer_->pass(timed++));
    cut("DEFORM and BLAS refit");
  }
  scene_.recordTlasBuild(encoder.get(), timer_->pass(timed++));
  cut("TLAS build");
  wgpuCommandEncoderClearBuffer(encoder.get(), counters_.get(), 0, counters_.size());
  for (size_t t = 0; t < tiles_.size(); ++t) {
    const Tile& tile = tiles_[t];
    auto offset = [&](uint32_t entry) { return uint32_t((t * entriesPerTile + entry) * paramStride_); };
    if (reset) wgpuCommandEncoderClearBuffer(encoder.get(), tile.frame.get(), 0, tile.frame.size());
    if (t > 0) wgpuCommandEncoderClearBuffer(encoder.get(), counters_.get(), 0, kTileCounterWords * 4);
    auto bindStage = [&](ComputePass& pass, WGPUComputePipeline pipeline, uint32_t entry, WGPUBindGroup group2) {
      pass.pipeline(pipeline)
          .bindGroup(0, tile.group0.get(), {offset(entry)})
          .bindGroup(1, scene_.bindGroup())
          .bindGroup(2, group2)
          .bindGroup(3, userGroups_[std::min(t, userGroups_.size() - 1)].get());
    };
    const auto pixelsGrid = grid(tile.pixels, maxX);
    const bool lastTile = t + 1 == tiles_.size();
    if (program_.mode() == ExecutionMode::Megakernel) {
      {
        ComputePass pass(encoder.get(), "MEGAKERNEL", timer_->pass(timed++));
        bindStage(pass, program_.megakernel_.get(), 0, emptyGroup_.get());
        pass.dispatch(pixelsGrid[0], pixelsGrid[1]);
      }
      cut(stageLabel("MEGAKERNEL", {}, t));
      {
        ComputePass pass(encoder.get(), "RESOLVE", timer_->pass(timed++));
        bindStage(pass, program_.resolve_.get(), entriesPerTile - 1, emptyGroup_.get());
        pass.dispatch(pixelsGrid[0], pixelsGrid[1]);
      }
      if (!lastTile) cut(stageLabel("RESOLVE", {}, t));
      continue;
    }
    {
      ComputePass pass(encoder.get(), "GENERATE", timer_->pass(timed++));
      bindStage(pass, program_.generate_.get(), 0, emptyGroup_.get());
      pass.dispatch(pixelsGrid[0], pixelsGrid[1]);
    }
    cut(stageLabel("GENERATE", {}, t));
    for (uint32_t b = 0; b < program_.maxDepth(); ++b) {
      {
        ComputePass pass(encoder.get(), "PREP", timer_->pass(timed++));
        pass.pipeline(program_.prep_.get())
            .bindGroup(0, tile.group0.get(), {offset(1 + b)})
            .bindGroup(1, emptyGroup_.get())
            .bindGroup(2, argsGroup_.get());
        pass.dispatch(1);
      }
      {
        ComputePass pass(encoder.get(), "TRACE", timer_->pass(timed++));
        bindStage(pass, program_.tracePaths_.get(), 1 + b, emptyGroup_.get());
        if (b > 0) {  // round 0's primary rays keep their pixel order (rtTraceSlot)
          pass.pipeline(program_.sortForTraceCount_.get()).dispatchIndirect(indirect_.get(), 0);
          pass.pipeline(program_.sortPrefix_.get()).dispatch(1);
          pass.pipeline(program_.sortForTraceScatter_.get()).dispatchIndirect(indirect_.get(), 0);
        }
        pass.pipeline(program_.tracePaths_.get()).dispatchIndirect(indirect_.get(), 0);
        pass.pipeline(program_.traceShadows_.get());
        pass.dispatchIndirect(indirect_.get(), 16);
      }
      cut(stageLabel("TRACE", b, t));
      {
        ComputePass pass(encoder.get(), "SHADE", timer_->pass(timed++));
        bindStage(pass, program_.shade_.get(), 1 + b, emptyGroup_.get());
        if (b > 0) {  // and are shaded in that order (rtShadeSlot)
          pass.pipeline(program_.sortForShadeCount_.get()).dispatchIndirect(indirect_.get(), 0);
          pass.pipeline(program_.sortPrefix_.get()).dispatch(1);
          pass.pipeline(program_.sortForShadeScatter_.get()).dispatchIndirect(indirect_.get(), 0);
        }
        pass.pipeline(program_.shade_.get()).dispatchIndirect(indirect_.get(), 32);
      }
      cut(stageLabel("SHADE", b, t));
    }
    {
      ComputePass pass(encoder.get(), "RESOLVE", timer_->pass(timed++));
      bindStage(pass, program_.resolve_.get(), entriesPerTile - 1, emptyGroup_.get());
      pass.dispatch(pixelsGrid[0], pixelsGrid[1]);
    }
    if (!lastTile) cut(stageLabel("RESOLVE", {}, t));
  }
  timer_->endFrame(encoder.get(), timed, frameIndex_);
  device_.submit(encoder.finish());
  pending_ = PendingWork{checked ? stageLabel("RESOLVE", {}, tiles_.size() - 1)
                                  : "frame " + std::to_string(frameIndex_) + " (its raygen, closesthit, miss or resolve)",
                         device_.submittedWorkDone(), checked ? stagesTotal : 0, stagesTotal, true};
  ++frameIndex_;
  timer_->submitted();
}

void Renderer::setStageProgress(StageProgress callback, double stagedAfterSeconds) {
  stageProgress_ = std::move(callback);
  stagedAfterSeconds_ = stagedAfterSeconds;
}

std::string Renderer::stageLabel(std::string_view pass, std::optional<uint32_t> round, size_t tile) const {
  std::string label(pass);
  if (round) label += " round " + std::to_string(*round);
  if (pass == "GENERATE") label += " (raygen)";
  else if (pass == "SHADE") label += " (closesthit or miss)";
  else if (pass == "RESOLVE") label += " (resolve)";
  else if (pass == "MEGAKERNEL") label += " (raygen, closesthit or miss)";
  if (tiles_.size() > 1) label += " of tile " + std::to_string(tile) + "/" + std::to_string(tiles_.size());
  return label;
}

void Renderer::waitFrame() const {
  if (!pending_) return;
  const PendingWork work = *std::exchange(pending_, std::nullopt);
  if (!device_.tryWait(work.done))
    device_.failTimeout(program_.file() + ": " + work.stage + " did not finish within " +
                        gpu::formatSeconds(device_.gpuTimeoutSeconds()) + " (the GPU timeout): an endless loop in a user stage?");
  if (work.endsFrame) lastFrameSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - frameStart_).count();
  if (stageProgress_ && work.stagesDone > 0) stageProgress_(work.stage, work.stagesDone, work.stagesTotal);
}

std::vector<uint32_t> Renderer::readFrameWords(uint32_t first, uint32_t count) const {
  waitFrame();
  std::vector<uint32_t> out(size_t(target_.width) * target_.height * count);
  for (const Tile& tile : tiles_) {
    const std::vector<uint32_t> words =
        gpu::readArray<uint32_t>(device_, tile.frame, size_t(tile.pixels) * kFrameWordsPerPixel);
    for (uint32_t i = 0; i < tile.pixels; ++i)
      std::memcpy(&out[(size_t(tile.first) + i) * count], &words[size_t(i) * kFrameWordsPerPixel + first], count * 4);
  }
  return out;
}

std::vector<float> Renderer::readImage() const {
  const std::vector<uint32_t> words = readFrameWords(kFrameOutputWord, 4);
  std::vector<float> image(words.size());
  std::memcpy(image.data(), words.data(), words.size() * 4);
  return image;
}

std::vector<float> Renderer::readLuminanceVariance() const {
  const std::vector<uint32_t> words = readFrameWords(kFrameVarianceWord, 1);
  std::vector<float> variance(words.size());
  std::memcpy(variance.data(), words.data(), words.size() * 4);
  return variance;
}

PixelSums Renderer::readSums() const {
  return PixelSums{target_.width, target_.height, firstSample_, samples_, readFrameWords(0, kSumWordsPerPixel)};
}

std::vector<Ray> Renderer::readRays(uint32_t buffer, uint32_t count, RayKind kind) const {
  if (program_.mode() != ExecutionMode::Wavefront) throw Error("readRays: the megakernel keeps no ray buffers");
  waitFrame();
  count = std::min(count, capacity_);
  const uint64_t first = uint64_t(buffer) * capacity_ + (kind == RayKind::Shadow ? capacity_ - count : 0);
  struct RayState {
    float origin[3], tMin, direction[3], tMax;
    uint32_t pixel, flags, mask, hitT, hitInstance, hitPrimitive, hitB1, hitB2;
  };
  static_assert(sizeof(RayState) == kRayStateBytes);
  const std::vector<RayState> states =
      gpu::readArray<RayState>(device_, rays_, count, first * kRayStateBytes);
  std::vector<Ray> out(count);
  for (uint32_t i = 0; i < count; ++i) {
    std::memcpy(&out[i].origin, states[i].origin, 12);
    std::memcpy(&out[i].direction, states[i].direction, 12);
    out[i].tMin = states[i].tMin;
    out[i].tMax = states[i].tMax;
  }
  return out;
}

uint64_t Renderer::rayStateBytes() const noexcept {
  if (program_.mode() != ExecutionMode::Wavefront) return 0;
  return rays_.size() + payloads_.size() + kOrderBytesPerSlot * capacity_;
}

std::vector<Renderer::FrameTile> Renderer::frameTiles() const {
  std::vector<FrameTile> out;
  for (const Tile& t : tiles_) out.push_back({t.first, t.pixels, t.frame.get()});
  return out;
}

FrameStats Renderer::readStats() const {
  waitFrame();
  const std::vector<uint32_t> c = gpu::readArray<uint32_t>(device_, counters_, kCounterWords);
  FrameStats s;
  s.overflowed = c[6];
  s.primary = c[7];
  s.secondary = c[8];
  s.shadow = c[9];
  s.pastMaxDepth = c[10];
  s.traced = c[11];
  // The wavefront counts primary and traced rays per round in PREP; the rest of what was traced after
  // round 0 and is not a shadow ray is secondary. The megakernel counts every kind as it emits.
  if (program_.mode() == ExecutionMode::Wavefront) s.secondary = s.traced - s.primary - s.shadow;
  return s;
}

}  // namespace rtwave
