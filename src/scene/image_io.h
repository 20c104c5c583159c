// Reading texture images (PNG, JPEG, ... through stb_image) and writing PNG.
#pragma once

#include <filesystem>
#include <string>

#include "rtwave/scene.h"

namespace rtwave {

// Decodes `file` into an RGBA8 texture with its mip chain. Throws SceneError("<file> (<usedBy>): ...")
// when the file is missing or cannot be decoded.
Texture loadTextureFile(const std::filesystem::path& file, const std::string& usedBy);

}  // namespace rtwave
