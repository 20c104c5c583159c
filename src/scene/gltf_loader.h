// The glTF parser behind loadGltf (files, in scene_files.cpp) and loadGltfFromMemory.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rtwave/loaders.h"

namespace rtwave {

// Reads an external file (a URI already resolved against the glTF's folder) into `out`, or sets `why`
// ("no such file", "is a directory, not a file", ...) and returns false.
using ExternalFileReader = bool (*)(const std::string& path, std::vector<unsigned char>& out, std::string& why);

// `name` stands for the file in messages; external buffers and images resolve against `baseDir` alone
// ("" for the current directory) through `readFile`, and are refused when it is nullptr (bytes from
// memory have no directory).
Scene parseGltf(std::span<const uint8_t> bytes, const std::string& name, const std::string& baseDir,
                ExternalFileReader readFile, LoadWarnings* warnings);

}  // namespace rtwave
