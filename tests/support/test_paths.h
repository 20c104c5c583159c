// Files the tests read: Debian's assimp-testmodels package (installed by setup.sh).
#pragma once

#include <filesystem>

namespace rtwave::test {

inline const std::filesystem::path kModels = "/usr/share/assimp/models";
inline const std::filesystem::path kBoxTextured = kModels / "glTF2/BoxTextured-glTF/BoxTextured.gltf";
inline const std::filesystem::path kCylinderEngine = kModels / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
inline const std::filesystem::path kSpiderObj = kModels / "OBJ/spider.obj";

}  // namespace rtwave::test
