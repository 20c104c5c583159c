// Scene files from the command line as real assets come: compressed, stripped, old, or with nothing to
// trace, and `rtwave info SCENE` to look at one before rendering it.
#include <gtest/gtest.h>

#include "cli/cli_support.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

const std::string kPrimitiveModes = (test::kModels / "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode").string();

TEST_F(Cli, CompressedAndStrippedGltfRender) {
  for (const std::string file : {(test::kModels / "glTF2/draco/2CylinderEngine.gltf").string(),
                                 kPrimitiveModes + "/Mesh_PrimitiveMode_04.gltf", kPrimitiveModes + "/Mesh_PrimitiveMode_12.gltf"}) {
    const Result r = run("render " + file + " --size 32x24 -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 0) << file << "\n" << r.output;
    EXPECT_EQ(readAll(path("x.png")).substr(1, 3), "PNG") << file;
  }
}

TEST_F(Cli, UnsupportedGltfSaysWhyInOneLine) {
  const struct {
    std::string file, expect;
  } cases[] = {
      {(test::kModels / "glTF/TwoBoxes/TwoBoxes.gltf").string(), "glTF 1.0 is not supported"},
      {(test::kModels / "glTF/BoxTextured-glTF-Binary/BoxTextured.glb").string(), "glTF 1.0 is not supported"},
      {kPrimitiveModes + "/Mesh_PrimitiveMode_01.gltf", "no triangle meshes reachable from the scene's nodes (mesh 0 (\"\") primitive 0 is LINES (mode 1)"},
  };
  for (const auto& c : cases) {
    const Result r = run("render " + c.file + " --size 8x8 -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 1) << c.file << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find(c.file + ": " + c.expect), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace rtwave
