// Files the tests read: Debian's assimp-testmodels package (installed by setup.sh).
#pragma once

#include <filesystem>

namespace rtwave::test {

inline const std::filesystem::path kModels = "/usr/share/assimp/models";
inline const std::filesystem::path kBoxTextured = kModels / "glTF2/BoxTextured-glTF/BoxTextured.gltf";
inline const std::filesystem::path kCylinderEngine = kModels / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
inline const std::filesystem::path kSpiderObj = kModels / "OBJ/spider.obj";
// Khronos' ClearCoatTest (glTF-Sample-Models) and BoxTextured in specular-glossiness, as Debian ships them.
inline const std::filesystem::path kClearCoatTest = kModels / "glTF2/ClearCoat-glTF/ClearCoatTest.gltf";
inline const std::filesystem::path kBoxSpecularGlossiness = kModels / "glTF2/BoxTextured-glTF-pbrSpecularGlossiness/BoxTextured.gltf";

}  // namespace rtwave::test
