#include "rtwave/gpu/buffer.h"

#include "gpu/commands.h"
#include "gpu/strings.h"
#include "rtwave/error.h"

namespace rtwave::gpu {

Buffer Buffer::create(const Device& device, uint64_t size, WGPUBufferUsage usage, std::string_view label) {
  Buffer buffer;
  buffer.size_ = (size + 3) & ~uint64_t{3};
  buffer.usage_ = usage;
  const uint64_t maxSize = device.limits().maxBufferSize;
  if (buffer.size_ > maxSize)
    throw GpuError("buffer \"" + std::string(label) + "\" needs " + std::to_string(buffer.size_) +
                   " bytes, over the device's maxBufferSize of " + std::to_string(maxSize));
  WGPUBufferDescriptor desc{};
  desc.label = toView(label);
  desc.usage = usage;
  desc.size = buffer.size_;
  buffer.handle_ = device.scoped("creating buffer \"" + std::string(label) + "\"", [&] {
    return BufferHandle(wgpuDeviceCreateBuffer(device.get(), &desc));
  });
  return buffer;
}

void upload(const Device& device, const Buffer& buffer, std::span<const std::byte> bytes, uint64_t offset) {
  if (bytes.empty()) return;
  if (bytes.size() % 4 == 0) {
    wgpuQueueWriteBuffer(device.queue(), buffer.get(), offset, bytes.data(), bytes.size());
    return;
  }
  std::vector<std::byte> padded(bytes.begin(), bytes.end());
  padded.resize((bytes.size() + 3) & ~size_t{3});
  wgpuQueueWriteBuffer(device.queue(), buffer.get(), offset, padded.data(), padded.size());
}

void fillWords(const Device& device, const Buffer& buffer, uint32_t word) {
  std::vector<uint32_t> words(buffer.size() / 4, word);
  uploadArray<uint32_t>(device, buffer, words);
}

struct Readback::State {
  const Device* device = nullptr;
  Buffer staging;
  uint64_t size = 0;
  bool started = false;
  bool done = false;
  WGPUMapAsyncStatus status = WGPUMapAsyncStatus_Error;
  std::string message;
  WGPUFuture future{};
};

Readback::Readback(const Device& device, WGPUCommandEncoder encoder, const Buffer& source, uint64_t offset,
                   uint64_t size)
    : state_(std::make_unique<State>()) {
  state_->device = &device;
  state_->size = (size + 3) & ~uint64_t{3};
  state_->staging = Buffer::create(device, state_->size, WGPUBufferUsage_MapRead | WGPUBufferUsage_CopyDst,
                                   "readback staging");
  wgpuCommandEncoderCopyBufferToBuffer(encoder, source.get(), offset, state_->staging.get(), 0, state_->size);
}

Readback::Readback(Readback&&) noexcept = default;
Readback& Readback::operator=(Readback&& other) noexcept {
  if (this != &other) {
    settle();
    state_ = std::move(other.state_);
  }
  return *this;
}

Readback::~Readback() { settle(); }

void Readback::settle() noexcept {
  if (!state_ || !state_->started || state_->done) return;
  (void)state_->device->tryWait(state_->future);  // a destructor cannot report a timeout
}

void Readback::start() {
  WGPUBufferMapCallbackInfo callback{};
  callback.mode = WGPUCallbackMode_AllowProcessEvents;
  callback.callback = [](WGPUMapAsyncStatus status, WGPUStringView message, void* userdata, void*) {
    auto* s = static_cast<State*>(userdata);
    s->done = true;
    s->status = status;
    s->message = toString(message);
  };
  callback.userdata1 = state_.get();
  state_->future = wgpuBufferMapAsync(state_->staging.get(), WGPUMapMode_Read, 0, state_->size, callback);
  state_->started = true;
}

bool Readback::ready() const {
  if (!state_->done) state_->device->processEvents();
  return state_->done;
}

std::vector<std::byte> Readback::wait() {
  if (!state_->done) state_->device->wait(state_->future);
  state_->device->throwIfError();
  if (state_->status != WGPUMapAsyncStatus_Success)
    throw GpuError("reading back a buffer failed: " + state_->message);
  const auto* data = static_cast<const std::byte*>(
      wgpuBufferGetConstMappedRange(state_->staging.get(), 0, state_->size));
  if (data == nullptr) throw GpuError("reading back a buffer failed: the mapped range is null");
  std::vector<std::byte> out(data, data + state_->size);
  wgpuBufferUnmap(state_->staging.get());
  return out;
}

std::vector<std::byte> readBuffer(const Device& device, const Buffer& source, uint64_t offset, uint64_t size) {
  CommandEncoder encoder(device, "readback");
  Readback readback(device, encoder.get(), source, offset, size);
  device.submit(encoder.finish());
  readback.start();
  std::vector<std::byte> bytes = readback.wait();
  bytes.resize(size);
  return bytes;
}

}  // namespace rtwave::gpu
