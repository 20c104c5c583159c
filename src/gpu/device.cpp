#include "rtwave/gpu/device.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "rtwave/gpu/handle.h"
#include "gpu/limits.h"
#include "gpu/platform.h"
#include "gpu/strings.h"
#include "rtwave/error.h"

namespace rtwave::gpu {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

struct AdapterRequest {
  WGPUAdapter adapter = nullptr;
  WGPURequestAdapterStatus status = WGPURequestAdapterStatus_Error;
  std::string message;
};

AdapterHandle requestAdapter(WGPUInstance instance, bool fallback, WGPUPowerPreference power,
                             std::string* message) {
  WGPURequestAdapterOptions options{};
  options.featureLevel = WGPUFeatureLevel_Core;
  options.powerPreference = power;
  options.forceFallbackAdapter = fallback ? 1 : 0;
  AdapterRequest request;
  WGPURequestAdapterCallbackInfo callback{};
  callback.mode = WGPUCallbackMode_AllowProcessEvents;
  callback.callback = [](WGPURequestAdapterStatus status, WGPUAdapter adapter, WGPUStringView msg,
                         void* userdata, void*) {
    auto* r = static_cast<AdapterRequest*>(userdata);
    r->status = status;
    r->adapter = adapter;
    r->message = toString(msg);
  };
  callback.userdata1 = &request;
  waitFuture(instance, wgpuInstanceRequestAdapter(instance, &options, callback));
  if (message != nullptr && !request.message.empty()) *message = request.message;
  return AdapterHandle(request.status == WGPURequestAdapterStatus_Success ? request.adapter : nullptr);
}

AdapterInfo readAdapterInfo(WGPUAdapter adapter) {
  WGPUAdapterInfo raw{};
  AdapterInfo info;
  if (wgpuAdapterGetInfo(adapter, &raw) != WGPUStatus_Success) return info;
  info.vendor = toString(raw.vendor);
  info.architecture = toString(raw.architecture);
  info.device = toString(raw.device);
  info.description = toString(raw.description);
  info.backend = raw.backendType;
  info.type = raw.adapterType;
  info.vendorId = raw.vendorID;
  info.deviceId = raw.deviceID;
  info.subgroupMinSize = raw.subgroupMinSize;
  info.subgroupMaxSize = raw.subgroupMaxSize;
  wgpuAdapterInfoFreeMembers(raw);
  return info;
}

bool matchesName(const AdapterInfo& info, const std::string& needle) {
  for (const std::string* field : {&info.description, &info.device, &info.vendor, &info.architecture})
    if (lower(*field).find(needle) != std::string::npos) return true;
  return false;
}

}  // namespace

// ---- AdapterChoice ----

AdapterChoice AdapterChoice::parse(std::string_view text) {
  std::string t = lower(text);
  if (t.empty() || t == "default") return {};
  if (t == "cpu") return {Kind::Cpu, {}};
  if (t == "gpu") return {Kind::Gpu, {}};
  return {Kind::Name, t};
}

AdapterChoice AdapterChoice::resolve(std::string_view explicitChoice) {
  if (!explicitChoice.empty()) return parse(explicitChoice);
  if (const char* env = std::getenv("RTWAVE_ADAPTER"); env != nullptr && *env != '\0') {
    AdapterChoice choice = parse(env);
    choice.source = "$RTWAVE_ADAPTER";
    return choice;
  }
  return {};
}

std::string AdapterChoice::describe() const {
  switch (kind) {
    case Kind::Default: return "default (a GPU if present, else the CPU adapter)";
    case Kind::Cpu: return "cpu";
    case Kind::Gpu: return "gpu";
    case Kind::Name: return "name containing \"" + name + "\"";
  }
  return {};
}

std::string AdapterInfo::name() const {
  for (const std::string* field : {&description, &device, &vendor})
    if (!field->empty()) return *field;
  return "unnamed adapter";
}

// ---- Device ----

struct Device::State {
  // Declaration order is release order reversed: the queue and device go before adapter and instance.
  InstanceHandle instance;
  AdapterHandle adapter;
  DeviceHandle device;
  QueueHandle queue;

  AdapterInfo info;
  WGPULimits adapterLimits{};
  WGPULimits deviceLimits{};
  std::vector<WGPUFeatureName> adapterFeatures;
  std::vector<WGPUFeatureName> deviceFeatures;
  std::vector<std::string> limitNotes;

  // Filled by Dawn's callbacks, which may run on another thread; drained by throwIfError().
  mutable CallbackMutex mutex;
  std::vector<std::string> errors;
  std::string lostMessage;
  bool lost = false;

  double gpuTimeoutSeconds = 0;     // 0: waits have no limit
  std::function<void(const std::string&)> onGpuTimeout;
  std::atomic<bool> hung = false;   // a wait timed out: the GPU may never finish its work
};

Device::Device(std::unique_ptr<State> state) noexcept : state_(std::move(state)) {}
Device::Device(Device&&) noexcept = default;
Device& Device::operator=(Device&&) noexcept = default;
Device::~Device() {
  // Destroying a device waits for its queue to drain, which a GPU stuck in an endless loop never
  // does: abandon it (the process is about to report the timeout and exit).
  if (state_ && state_->hung) {
    state_->queue.abandon();
    state_->device.abandon();
    state_->adapter.abandon();
    state_->instance.abandon();
  }
}

Device Device::create(const DeviceOptions& options) {
  auto state = std::make_unique<State>();
  state->gpuTimeoutSeconds = std::max(0.0, options.gpuTimeoutSeconds);
  state->onGpuTimeout = options.onGpuTimeout;
  state->instance = InstanceHandle(wgpuCreateInstance(nullptr));
  if (!state->instance) throw NoAdapterError("wgpuCreateInstance failed: the Dawn library could not start");
  WGPUInstance instance = state->instance.get();

  const AdapterChoice choice = AdapterChoice::resolve(options.adapter);
  // The standard API cannot enumerate adapters; these three requests reach every adapter Dawn ranks
  // first for some preference. Dawn does not count lavapipe as a "fallback" adapter (that is its
  // SwiftShader), so the CPU adapter usually answers the first request on a machine without a GPU.
  std::string dawnMessage;
  std::vector<std::pair<AdapterHandle, AdapterInfo>> candidates;
  for (auto [fallback, power] : {std::pair{false, WGPUPowerPreference_HighPerformance},
                                 std::pair{false, WGPUPowerPreference_LowPower},
                                 std::pair{true, WGPUPowerPreference_Undefined}}) {
    AdapterHandle candidate = requestAdapter(instance, fallback, power, &dawnMessage);
    if (!candidate) continue;
    AdapterInfo info = readAdapterInfo(candidate.get());
    // Dawn's Null backend accepts every call and executes nothing: never render on it.
    if (info.backend == WGPUBackendType_Null) continue;
    const bool known = std::any_of(candidates.begin(), candidates.end(), [&](const auto& c) {
      return c.second.name() == info.name() && c.second.deviceId == info.deviceId;
    });
    if (!known) candidates.emplace_back(std::move(candidate), std::move(info));
  }
  auto accepts = [&](const AdapterInfo& info) {
    switch (choice.kind) {
      case AdapterChoice::Kind::Cpu: return info.type == WGPUAdapterType_CPU;
      case AdapterChoice::Kind::Gpu: return info.type != WGPUAdapterType_CPU;
      case AdapterChoice::Kind::Name: return matchesName(info, choice.name);
      case AdapterChoice::Kind::Default: return true;
    }
    return false;
  };
  // Default: a GPU when there is one, else whatever there is (the CPU adapter).
  auto chosen = std::find_if(candidates.begin(), candidates.end(), [&](const auto& c) {
    return accepts(c.second) &&
           (choice.kind != AdapterChoice::Kind::Default || c.second.type != WGPUAdapterType_CPU);
  });
  if (chosen == candidates.end() && choice.kind == AdapterChoice::Kind::Default) chosen = candidates.begin();
  if (chosen == candidates.end()) {
    if (candidates.empty()) throw NoAdapterError(diagnoseNoAdapter(dawnMessage));
    std::string list;
    for (const auto& c : candidates)
      list += (list.empty() ? "" : ", ") + c.second.name() + " (" + std::string(adapterTypeName(c.second.type)) + ")";
    const std::string asked = choice.source == "--adapter" ? "--adapter " + choice.describe() : choice.source + " (" + choice.describe() + ")";
    throw NoAdapterError("no WebGPU adapter matches " + asked + "; adapters found: " + list);
  }
  AdapterHandle adapter = std::move(chosen->first);
  state->adapter = std::move(adapter);
  WGPUAdapter rawAdapter = state->adapter.get();
  state->info = readAdapterInfo(rawAdapter);
  state->adapterLimits = undefinedLimits();
  if (wgpuAdapterGetLimits(rawAdapter, &state->adapterLimits) != WGPUStatus_Success)
    throw GpuError("wgpuAdapterGetLimits failed for " + state->info.name());
  WGPUSupportedFeatures features{};
  wgpuAdapterGetFeatures(rawAdapter, &features);
  state->adapterFeatures.assign(features.features, features.features + features.featureCount);
  wgpuSupportedFeaturesFreeMembers(features);

  // Limits: each wish, capped at what the adapter offers; shortfalls are noted.
  WGPULimits required = undefinedLimits();
  if (!options.defaultLimitsOnly) {
    auto wish = [&](const char* name, auto& field, auto offered, auto wanted, bool explicitlySet) {
      auto value = std::min<decltype(offered)>(offered, wanted);
      field = value;
      if (offered < wanted) {
        std::string text = std::string(name) + ": wanted " + std::to_string(wanted) + ", adapter offers " +
                           std::to_string(offered) + "; using " + std::to_string(value);
        if (explicitlySet) std::cerr << "rtwave: " << text << "\n";
        state->limitNotes.push_back(std::move(text));
      }
    };
    const WGPULimits& a = state->adapterLimits;
#define RTWAVE_WISH(field, fallback) \
  wish(#field, required.field, a.field, options.field.value_or(fallback), options.field.has_value())
    RTWAVE_WISH(maxBufferSize, uint64_t{2} << 30);
    RTWAVE_WISH(maxStorageBufferBindingSize, uint64_t{1} << 30);
    RTWAVE_WISH(maxStorageBuffersPerShaderStage, 10u);
    RTWAVE_WISH(maxComputeWorkgroupsPerDimension, 65535u);
    RTWAVE_WISH(maxComputeWorkgroupStorageSize, 32768u);
    RTWAVE_WISH(maxComputeInvocationsPerWorkgroup, 1024u);
    RTWAVE_WISH(maxComputeWorkgroupSizeX, 1024u);
#undef RTWAVE_WISH
  }

  std::vector<WGPUFeatureName> wanted;
  auto offered = [&](WGPUFeatureName f) {
    return std::find(state->adapterFeatures.begin(), state->adapterFeatures.end(), f) !=
           state->adapterFeatures.end();
  };
  if (options.timestamps && offered(WGPUFeatureName_TimestampQuery))
    wanted.push_back(WGPUFeatureName_TimestampQuery);
  for (WGPUFeatureName f : {WGPUFeatureName_Subgroups, WGPUFeatureName_ShaderF16})
    if (offered(f)) wanted.push_back(f);

  WGPUDeviceDescriptor desc{};
  desc.label = toView("rtwave device");
  desc.requiredFeatureCount = wanted.size();
  desc.requiredFeatures = wanted.data();
  desc.requiredLimits = &required;
  desc.defaultQueue.label = toView("rtwave queue");
  desc.deviceLostCallbackInfo.mode = WGPUCallbackMode_AllowSpontaneous;
  desc.deviceLostCallbackInfo.callback = [](WGPUDevice const*, WGPUDeviceLostReason reason,
                                            WGPUStringView message, void* userdata, void*) {
    if (reason == WGPUDeviceLostReason_Destroyed || reason == WGPUDeviceLostReason_CallbackCancelled) return;
    auto* s = static_cast<State*>(userdata);
    std::lock_guard lock(s->mutex);
    s->lost = true;
    s->lostMessage = toString(message);
  };
  desc.deviceLostCallbackInfo.userdata1 = state.get();
  desc.uncapturedErrorCallbackInfo.callback = [](WGPUDevice const*, WGPUErrorType type,
                                                 WGPUStringView message, void* userdata, void*) {
    auto* s = static_cast<State*>(userdata);
    std::lock_guard lock(s->mutex);
    s->errors.push_back(std::string(errorTypeName(type)) + ": " + toString(message));
  };
  desc.uncapturedErrorCallbackInfo.userdata1 = state.get();

  struct DeviceRequest {
    WGPUDevice device = nullptr;
    WGPURequestDeviceStatus status = WGPURequestDeviceStatus_Error;
    std::string message;
  } request;
  WGPURequestDeviceCallbackInfo callback{};
  callback.mode = WGPUCallbackMode_AllowProcessEvents;
  callback.callback = [](WGPURequestDeviceStatus status, WGPUDevice device, WGPUStringView message,
                         void* userdata, void*) {
    auto* r = static_cast<DeviceRequest*>(userdata);
    r->status = status;
    r->device = device;
    r->message = toString(message);
  };
  callback.userdata1 = &request;
  waitFuture(instance, wgpuAdapterRequestDevice(rawAdapter, &desc, callback));
  if (request.status != WGPURequestDeviceStatus_Success || request.device == nullptr)
    throw GpuError("creating a device on " + state->info.name() + " failed: " + request.message);
  state->device = DeviceHandle(request.device);
  state->queue = QueueHandle(wgpuDeviceGetQueue(request.device));
  state->deviceLimits = undefinedLimits();
  wgpuDeviceGetLimits(request.device, &state->deviceLimits);
  state->deviceFeatures = std::move(wanted);
  return Device(std::move(state));
}

WGPUInstance Device::instance() const noexcept { return state_->instance.get(); }
WGPUAdapter Device::adapter() const noexcept { return state_->adapter.get(); }
WGPUDevice Device::get() const noexcept { return state_->device.get(); }
WGPUQueue Device::queue() const noexcept { return state_->queue.get(); }
const AdapterInfo& Device::adapterInfo() const noexcept { return state_->info; }
const WGPULimits& Device::adapterLimits() const noexcept { return state_->adapterLimits; }
const std::vector<WGPUFeatureName>& Device::adapterFeatures() const noexcept { return state_->adapterFeatures; }
const WGPULimits& Device::limits() const noexcept { return state_->deviceLimits; }
const std::vector<std::string>& Device::limitNotes() const noexcept { return state_->limitNotes; }

bool Device::hasFeature(WGPUFeatureName feature) const noexcept {
  const auto& f = state_->deviceFeatures;
  return std::find(f.begin(), f.end(), feature) != f.end();
}

void Device::wait(WGPUFuture future) const {
  if (!waitWithinTimeout(future))
    failTimeout("the GPU did not finish its work within " + formatSeconds(state_->gpuTimeoutSeconds) + " (the GPU timeout)");
}

void Device::failTimeout(const std::string& message) const {
  if (state_->onGpuTimeout) state_->onGpuTimeout(message);
  throw GpuTimeoutError(message);
}

bool Device::tryWait(WGPUFuture future) const noexcept {
  try {
    return waitWithinTimeout(future);
  } catch (const GpuError&) {
    return true;  // WaitAny itself failed: nothing left to wait for
  }
}

bool Device::waitWithinTimeout(WGPUFuture future) const {
  if (state_->hung) return false;
  if (waitFuture(state_->instance.get(), future, state_->gpuTimeoutSeconds)) return true;
  state_->hung = true;
  return false;
}

double Device::gpuTimeoutSeconds() const noexcept { return state_->gpuTimeoutSeconds; }

WGPUFuture Device::submittedWorkDone() const {
  WGPUQueueWorkDoneCallbackInfo callback{};
  callback.mode = WGPUCallbackMode_AllowProcessEvents;
  callback.callback = [](WGPUQueueWorkDoneStatus, void*, void*) {};
  return wgpuQueueOnSubmittedWorkDone(state_->queue.get(), callback);
}

std::string formatSeconds(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", seconds);
  return buf;
}

void Device::processEvents() const { wgpuInstanceProcessEvents(state_->instance.get()); }

void Device::throwIfError() const {
  std::string text;
  {
    std::lock_guard lock(state_->mutex);
    if (state_->lost) {
      throw GpuError("the WebGPU device (" + state_->info.name() + ") was lost: " + state_->lostMessage);
    }
    if (state_->errors.empty()) return;
    for (const auto& e : state_->errors) text += (text.empty() ? "" : "\n") + e;
    state_->errors.clear();
  }
  throw GpuError("WebGPU " + text);
}

void Device::submit(CommandBufferHandle commands) const {
  WGPUCommandBuffer raw = commands.get();
  wgpuQueueSubmit(state_->queue.get(), 1, &raw);
  throwIfError();
}

void Device::waitIdle() const {
  wait(submittedWorkDone());
  throwIfError();
}

void Device::pushScopes() const {
  wgpuDevicePushErrorScope(state_->device.get(), WGPUErrorFilter_OutOfMemory);
  wgpuDevicePushErrorScope(state_->device.get(), WGPUErrorFilter_Validation);
}

void Device::popScopes(std::string_view what) const {
  const std::string first = popScopesMessage();
  if (!first.empty()) throw GpuError(std::string(what) + ": " + first);
}

std::string Device::popScopesMessage() const {
  std::string first;
  for (int i = 0; i < 2; ++i) {
    std::string message;
    WGPUPopErrorScopeCallbackInfo callback{};
    callback.mode = WGPUCallbackMode_AllowProcessEvents;
    callback.callback = [](WGPUPopErrorScopeStatus status, WGPUErrorType type, WGPUStringView msg,
                           void* userdata, void*) {
      if (status == WGPUPopErrorScopeStatus_Success && type != WGPUErrorType_NoError)
        *static_cast<std::string*>(userdata) = std::string(errorTypeName(type)) + ": " + toString(msg);
    };
    callback.userdata1 = &message;
    wait(wgpuDevicePopErrorScope(state_->device.get(), callback));
    if (first.empty()) first = std::move(message);
  }
  return first;
}

}  // namespace rtwave::gpu
