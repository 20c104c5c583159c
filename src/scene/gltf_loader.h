// The glTF parser behind loadGltf (files, in scene_files.cpp) and loadGltfFromMemory.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "rtwave/loaders.h"

namespace rtwave {

// `name` stands for the file in messages; external buffers and images resolve against `baseDir`, and
// are refused when it is empty (bytes from memory have no directory).
Scene parseGltf(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir, LoadWarnings* warnings);

}  // namespace rtwave
