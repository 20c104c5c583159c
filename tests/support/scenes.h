// The scenes the accel and reference tests run on, by name: the built-ins and Debian's real glTF files.
#pragma once

#include <cctype>
#include <string>
#include <vector>

#include "rtwave/loaders.h"
#include "support/test_paths.h"

namespace rtwave::test {

inline std::vector<std::string> testSceneNames() {
  return {"triangle", "cubes:4", "atrium", kBoxTextured.string(), kCylinderEngine.string()};
}

// A short name for test output.
inline std::string shortName(const std::string& scene) {
  const size_t slash = scene.find_last_of('/');
  return slash == std::string::npos ? scene : scene.substr(slash + 1);
}

// A gtest parameter name for a scene: its short name with every non-alphanumeric character as '_'.
struct SceneParamName {
  template <typename Info>
  std::string operator()(const Info& info) const {
    std::string name = shortName(info.param);
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
  }
};

}  // namespace rtwave::test
