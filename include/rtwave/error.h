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

// A scene file that cannot be loaded: the message starts with the file's path and names the problem
// (missing buffer, index out of range, unreadable image, truncated file, ...).
class SceneError : public Error {
 public:
  using Error::Error;
};

}  // namespace rtwave
