// GPU buffers: creation, upload, and asynchronous readback through a mappable staging buffer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "rtwave/gpu/device.h"
#include "rtwave/gpu/handle.h"

namespace rtwave::gpu {

class Buffer {
 public:
  Buffer() = default;
  // Size is rounded up to a multiple of 4 (WebGPU's copy granularity).
  static Buffer create(const Device& device, uint64_t size, WGPUBufferUsage usage, std::string_view label);

  [[nodiscard]] WGPUBuffer get() const noexcept { return handle_.get(); }
  [[nodiscard]] uint64_t size() const noexcept { return size_; }
  [[nodiscard]] WGPUBufferUsage usage() const noexcept { return usage_; }
  explicit operator bool() const noexcept { return static_cast<bool>(handle_); }

 private:
  BufferHandle handle_;
  uint64_t size_ = 0;
  WGPUBufferUsage usage_ = WGPUBufferUsage_None;
};

// Writes `bytes` at `offset` through the queue (ordered before any later submit).
void upload(const Device& device, const Buffer& buffer, std::span<const std::byte> bytes, uint64_t offset = 0);

template <typename T>
void uploadArray(const Device& device, const Buffer& buffer, std::span<const T> values, uint64_t offset = 0) {
  upload(device, buffer, std::as_bytes(values), offset);
}

// Fills the whole buffer with one repeated 32-bit word: poisons an output before a check.
void fillWords(const Device& device, const Buffer& buffer, uint32_t word);

// A range of a buffer being copied to a staging buffer and mapped; ready() polls without blocking.
// Destroying an unfinished readback waits for it, so the map callback never outlives its state.
class Readback {
 public:
  Readback() = default;
  // Records the copy into `encoder`; call start() after submitting that encoder's commands.
  Readback(const Device& device, WGPUCommandEncoder encoder, const Buffer& source, uint64_t offset,
           uint64_t size);
  Readback(Readback&&) noexcept;
  Readback& operator=(Readback&&) noexcept;
  ~Readback();

  void start();
  [[nodiscard]] bool ready() const;       // processes events; true once mapped (or failed)
  std::vector<std::byte> wait();          // blocks; throws GpuError if mapping failed

 private:
  void settle() noexcept;  // waits for a started, unfinished map
  struct State;
  std::unique_ptr<State> state_;
};

// Copies `size` bytes from `source` (needs CopySrc) and blocks until they are on the CPU.
std::vector<std::byte> readBuffer(const Device& device, const Buffer& source, uint64_t offset, uint64_t size);

template <typename T>
std::vector<T> readArray(const Device& device, const Buffer& source, size_t count, uint64_t offset = 0) {
  std::vector<std::byte> bytes = readBuffer(device, source, offset, count * sizeof(T));
  std::vector<T> out(count);
  std::memcpy(out.data(), bytes.data(), count * sizeof(T));
  return out;
}

}  // namespace rtwave::gpu
