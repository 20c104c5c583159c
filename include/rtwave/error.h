// Errors rtwave reports. The library never exits the process: every failure a caller can cause
// (bad data, a missing driver, a limit the adapter lacks, a WebGPU validation error) is thrown as
// one of these, with a message that names the file, line, limit or package involved.
#pragma once

#include <stdexcept>
#include <string>

namespace rtwave {

// Base of every error rtwave throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// No usable WebGPU adapter or device: the message says what is missing and which package provides it.
class NoAdapterError : public Error {
 public:
  using Error::Error;
};

// A WebGPU validation, out-of-memory or internal error, or a lost device.
class GpuError : public Error {
 public:
  using Error::Error;
};

// GPU work did not finish within the GPU timeout (DeviceOptions::gpuTimeoutSeconds): an endless
// loop in a user stage, typically. The device is unusable afterwards and is abandoned, not destroyed;
// a process should report it and exit (see DeviceOptions::onGpuTimeout: the driver's threads may
// still be running the loop, and destructors or exit handlers may wait for them).
class GpuTimeoutError : public GpuError {
 public:
  using GpuError::GpuError;
};

// A scene file that cannot be loaded: the message starts with the file's path and names the problem
// (missing buffer, index out of range, unreadable image, truncated file, ...).
class SceneError : public Error {
 public:
  using Error::Error;
};

}  // namespace rtwave
