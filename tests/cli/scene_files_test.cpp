// Scene files from the command line as real assets come: compressed, stripped, old, or with nothing to
// trace, and `rtwave info SCENE` to look at one before rendering it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "cli/cli_support.h"
#include "rtwave/accel/scene_accel.h"
#include "rtwave/loaders.h"
#include "support/meshopt_asset.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

const std::string kPrimitiveModes = (test::kModels / "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode").string();

TEST_F(Cli, CompressedAndStrippedGltfRender) {
  for (const std::string& file : {(test::kModels / "glTF2/draco/2CylinderEngine.gltf").string(),
                                 kPrimitiveModes + "/Mesh_PrimitiveMode_04.gltf", kPrimitiveModes + "/Mesh_PrimitiveMode_12.gltf"}) {
    const Result r = run("render " + file + " --size 32x24 -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 0) << file << "\n" << r.output;
    EXPECT_EQ(readAll(path("x.png")).substr(1, 3), "PNG") << file;
  }
}

TEST_F(Cli, MeshoptCompressedGltfRendersAsTheUncompressedMeshDoes) {
  const test::GridMesh g = test::grid(8);
  std::ofstream(path("grid.gltf")) << test::meshoptGltf(g, "TRIANGLES");
  const std::vector<uint8_t> glb = test::meshoptGlb(g);
  std::ofstream(path("grid.glb"), std::ios::binary).write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
  Result r = run("info " + path("grid.glb"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("1 (128 triangles)"), std::string::npos) << r.output;
  for (const char* file : {"grid.gltf", "grid.glb"}) {
    r = run("render " + path(file) + " --program triangle --size 32x24 --aov depth -o " + path(std::string(file) + ".pfm"));
    ASSERT_EQ(r.exitCode, 0) << file << "\n" << r.output;
  }
  EXPECT_EQ(readAll(path("grid.gltf.pfm")), readAll(path("grid.glb.pfm")));
  // Broken compressed data is an error naming the file and the view.
  std::ofstream(path("broken.gltf")) << test::meshoptGltf(g, "TRIANGLES", /*corrupt=*/true);
  r = run("render " + path("broken.gltf") + " --size 8x8 -o " + path("x.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("broken.gltf: buffer view 0 (meshopt): the compressed data is malformed"), std::string::npos) << r.output;
}

TEST_F(Cli, UnsupportedFilesSayWhyInOneLine) {
  const struct {
    std::string file, expect;
  } cases[] = {
      {(test::kModels / "glTF/TwoBoxes/TwoBoxes.gltf").string(), "glTF 1.0 is not supported"},
      {(test::kModels / "glTF/BoxTextured-glTF-Binary/BoxTextured.glb").string(), "glTF 1.0 is not supported"},
      {kPrimitiveModes + "/Mesh_PrimitiveMode_01.gltf", "no triangle meshes reachable from the scene's nodes (mesh 0 (\"\") primitive 0 is LINES (mode 1)"},
      {(test::kModels / "glTF2/TestNoRootNode/NoScene.gltf").string(), "the file has no nodes, so nothing places a mesh"},
      {(test::kModels / "glTF2/wrongTypes/badArray.gltf").string(), "no triangle meshes reachable from the scene's nodes (mesh 0 (\"Mesh\") has no primitives"},
      {(test::kModels / "OBJ/box_UTF16BE.obj").string(), "the file is UTF-16 text"},
      {(test::kModels / "OBJ/testline.obj").string(), "no faces, only points or lines"},
      {(test::kModels / "OBJ/point_cloud.obj").string(), "no faces ("},
  };
  for (const auto& c : cases) {
    const Result r = run("render " + c.file + " --size 8x8 -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 1) << c.file << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find(c.file + ": " + c.expect), std::string::npos) << r.output;
  }
}

// The value after "label:" on its line of `text`.
std::string field(const std::string& text, const std::string& label) {
  const size_t at = text.find(label + ":");
  if (at == std::string::npos) return {};
  const size_t begin = text.find_first_not_of(' ', at + label.size() + 1), end = text.find('\n', at);
  return text.substr(begin, end - begin);
}

TEST_F(Cli, InfoDescribesASceneAndItsCameraRoundTrips) {
  const std::string fern = std::string(RTWAVE_SOURCE_DIR) + "/examples/assets/fern.gltf";
  const Result r = run("info " + fern);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(field(r.output, "meshes"), "1 (20 triangles)") << r.output;
  EXPECT_EQ(field(r.output, "instances"), "1 (20 triangles placed)") << r.output;
  EXPECT_NE(field(r.output, "materials").find("2 (2 textured"), std::string::npos) << r.output;
  EXPECT_NE(field(r.output, "materials").find("1 alpha-masked"), std::string::npos) << r.output;
  EXPECT_EQ(field(r.output, "textures").substr(0, 1), "2") << r.output;
  EXPECT_NE(field(r.output, "bounds").find("-3,0,-3 .. 3,"), std::string::npos) << r.output;
  EXPECT_EQ(field(r.output, "warnings"), "none") << r.output;
  // The printed camera, passed back, renders exactly the default view.
  const std::string camera = field(r.output, "camera");
  ASSERT_EQ(camera.rfind("--camera ", 0), 0u) << r.output;
  const std::string common = "render " + fern + " --program triangle --size 32x24 ";
  ASSERT_EQ(run(common + "-o " + path("default.pfm")).exitCode, 0);
  const Result again = run(common + camera.substr(0, camera.find("  ")) + " -o " + path("printed.pfm"));
  ASSERT_EQ(again.exitCode, 0) << again.output;
  EXPECT_EQ(readAll(path("default.pfm")), readAll(path("printed.pfm")));
}

TEST_F(Cli, InfoNamesAGuessedCameraLargeUnitsAndTheLoadersWarnings) {
  Result r = run("info " + (test::kModels / "OBJ/spider.obj").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(field(r.output, "camera").find("placed to frame the bounds"), std::string::npos) << r.output;
  r = run("info " + test::kCylinderEngine.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(field(r.output, "bounds").find("a model in mm or cm?"), std::string::npos) << r.output;
  EXPECT_EQ(field(r.output, "camera").find("placed"), std::string::npos) << "the file has a camera\n" << r.output;
  // Mesh_PrimitiveMode_03 has a line strip beside nothing else: an error. A file with triangles and
  // a skipped line primitive lists the warning.
  r = run("info " + kPrimitiveModes + "/Mesh_PrimitiveMode_03.gltf");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_EQ(ownLines(r.output), 1u) << r.output;
  std::ofstream(path("mixed.gltf")) << R"({"asset": {"version": "2.0"},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}, {"attributes": {"POSITION": 0}, "mode": 1}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
  r = run("info " + path("mixed.gltf"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(field(r.output, "warnings"), "1") << r.output;
  EXPECT_NE(r.output.find("LINES (mode 1), not triangles; skipped"), std::string::npos) << r.output;
}

// KHR_materials_variants: `info` lists them, `--variant` picks one (its material changes the image),
// and a name the file lacks is refused in one line naming those it has.
TEST_F(Cli, MaterialVariantsAreListedAndSelected) {
  std::ofstream(path("variants.gltf")) << R"({"asset": {"version": "2.0"},
    "extensions": {"KHR_materials_variants": {"variants": [{"name": "plain"}, {"name": "ocean"}]}},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
    "materials": [{"name": "sand", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.8, 0.5, 1]}},
                  {"name": "sea", "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.2, 0.6, 1]}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0,
                                "extensions": {"KHR_materials_variants": {"mappings": [{"material": 1, "variants": [1]}]}}}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
  const Result info = run("info " + path("variants.gltf"));
  ASSERT_EQ(info.exitCode, 0) << info.output;
  EXPECT_NE(field(info.output, "variants").find("2 (--variant NAME)"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("  ocean\n"), std::string::npos) << info.output;
  const std::string common = "render " + path("variants.gltf") + " --program sponza --size 16x16 ";
  ASSERT_EQ(run(common + "-o " + path("default.pfm")).exitCode, 0);
  const Result ocean = run(common + "--variant ocean -o " + path("ocean.pfm"));
  ASSERT_EQ(ocean.exitCode, 0) << ocean.output;
  EXPECT_NE(readAll(path("default.pfm")), readAll(path("ocean.pfm"))) << "the variant did not change the material";
  const Result plain = run(common + "--variant plain -o " + path("plain.pfm"));
  ASSERT_EQ(plain.exitCode, 0) << plain.output;
  EXPECT_EQ(readAll(path("default.pfm")), readAll(path("plain.pfm"))) << "a variant that maps nothing keeps the defaults";
  const Result bad = run(common + "--variant desert -o " + path("x.pfm"));
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_EQ(ownLines(bad.output), 1u) << bad.output;
  EXPECT_NE(bad.output.find(R"(no material variant "desert")"), std::string::npos) << bad.output;
}

// How many percent more `records` are than `triangles`, as `info --bvh` prints it.
std::string percentMore(size_t records, size_t triangles) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(1) << 100.0 * (double(records) / double(triangles) - 1.0);
  return text.str();
}

// `info SCENE --bvh` prints what rtwave builds for the scene, as the library builds it.
TEST_F(Cli, InfoWithBvhPrintsTheAccelerationStructures) {
  const SceneAccel accel = buildSceneAccel(loadScene("cubes:3"));
  const SceneAccel lbvh = buildSceneAccel(loadScene("cubes:3"), {}, TlasBuilder::Lbvh);
  Result r = run("info cubes:3 --bvh");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // cubes:3 instances one cube mesh: its nodes of 48 bytes and triangles of 48 are all the records.
  const Blas& cube = accel.blas.at(0);
  ASSERT_EQ(cube.nodes.size() + cube.triangles.size(), accel.blasRecords.size());
  for (const std::string& expect :
       {"blas:         " + std::to_string(cube.nodes.size()) + " wide nodes (" + std::to_string(cube.nodes.size() * 48) + " B), " +
            std::to_string(cube.triangles.size()) + " triangle records (" + std::to_string(cube.triangles.size() * 48) +
            " B; " + percentMore(cube.triangles.size(), loadScene("cubes:3").meshes.at(0).triangleCount()) +
            "% more than the meshes' triangles",
        "tlas:         27 instances, rebuilt on the GPU every frame; ploc (the default): height " +
            std::to_string(accel.tlas.height) + " after " + std::to_string(accel.tlas.plocRounds) + " rounds; lbvh: depth " +
            std::to_string(lbvh.tlas.depth) + "\n"})
    EXPECT_NE(r.output.find(expect), std::string::npos) << expect << "\n" << r.output;
  EXPECT_EQ(run("info cubes:3").output.find("blas:"), std::string::npos) << "without --bvh, info builds nothing";
  r = run("info --bvh");
  EXPECT_NE(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("--bvh requires scene"), std::string::npos) << r.output;
}


// SPEC §9: a sequence (one pipeline, posed on the GPU frame after frame) gives, frame for frame, the
// bytes single --time renders give; `info` lists what moves.
TEST_F(Cli, SequenceFramesEqualSingleTimeRenders) {
  const std::string cube = (test::kModels / "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf").string();
  Result r = run("render " + cube + " --size 24x24 --aov depth --frames 2:6:2 --fps 4 -o " + path("seq_%03d.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::string previous;
  for (int frame : {2, 4, 6}) {
    char name[32];
    std::snprintf(name, sizeof name, "seq_%03d.pfm", frame);
    const std::string single = path(std::string("single_") + name);
    r = run("render " + cube + " --size 24x24 --aov depth --time " + std::to_string(frame / 4.0) + " -o " + single);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string inSequence = readAll(path(name));
    EXPECT_EQ(inSequence, readAll(single)) << "frame " << frame;
    EXPECT_NE(inSequence, previous) << "frame " << frame << " is the frame before it: nothing moved";
    previous = inSequence;
  }
  r = run("render " + cube + " --size 8x8 --frames 0:3 -o " + path("no_number.png"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("needs one frame number"), std::string::npos) << r.output;
  // --shutter blurs what moves (the AOV's depth is the first hit at each ray's time); a shutter that
  // closes before it opens is refused as options are.
  r = run("render " + cube + " --size 24x24 --aov depth --time 1 --shutter 0:0.5 -o " + path("blur.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(readAll(path("blur.pfm")), readAll(path("seq_004.pfm")));
  r = run("render " + cube + " --size 8x8 --shutter 0.5:0 -o " + path("x.png"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("is not OPEN:CLOSE"), std::string::npos) << r.output;
  r = run("info " + cube);
  EXPECT_NE(r.output.find("animations:   1 on one clock"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("morphs:       1 meshes with morph targets (2 targets)"), std::string::npos) << r.output;
  r = run("render " + cube + " --size 8x8 --animation walk -o " + path("x.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("no animation \"walk\""), std::string::npos) << r.output;
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

// A square from -s to s in x and y, as glTF vertex coordinates (not a node scale).
std::string squareOfSize(float s) {
  const float p[12] = {-s, -s, 0, s, -s, 0, s, s, 0, -s, s, 0};
  const uint32_t index[6] = {0, 1, 2, 0, 2, 3};
  std::vector<uint8_t> bytes(72);
  std::memcpy(bytes.data(), p, 48);
  std::memcpy(bytes.data() + 48, index, 24);
  std::ostringstream min, max;
  min << std::setprecision(9) << -s;
  max << std::setprecision(9) << s;
  return R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,)" +
         test::base64(bytes) + R"("}], "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [)" + min.str() + "," + min.str() +
         R"(, 0], "max": [)" + max.str() + "," + max.str() + R"(, 0]},
                  {"bufferView": 1, "componentType": 5125, "count": 6, "type": "SCALAR"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}], "nodes": [{"mesh": 0}]})";
}

// Pixels of a depth AOV that hit something.
size_t hits(const std::string& pfm) {
  int w = 0, h = 0;
  const std::vector<float> depth = readPfm(pfm, w, h, 1);
  return size_t(std::count_if(depth.begin(), depth.end(), [](float d) { return std::isfinite(d); }));
}

TEST_F(Cli, HugeModelsAreTracedAsSmallOnesAndTooHugeOnesRefusedNamingTheExtent) {
  // Framed by the default camera, the square covers the same pixels at every scale: the triangle test
  // once overflowed past ~7e12 (t as a cubic of the coordinates) and missed everything.
  size_t small = 0;
  for (float s : {1.0f, 1e13f, 1e17f}) {
    SCOPED_TRACE(s);
    std::ofstream(path("square.gltf")) << squareOfSize(s);
    const Result r = run("render " + path("square.gltf") + " --aov depth --size 32x32 -o " + path("d.pfm"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const size_t n = hits(path("d.pfm"));
    if (s == 1.0f) small = n;
    EXPECT_GT(n, 100u);
    EXPECT_EQ(n, small);
  }
  std::ofstream(path("huge.gltf")) << squareOfSize(1e20f);
  const Result r = run("render " + path("huge.gltf") + " --aov depth --size 32x32 -o " + path("h.pfm"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find(path("huge.gltf") + ": mesh"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reaches 1e+20 units from the origin, past the 1e+18"), std::string::npos) << r.output;
}


}  // namespace
}  // namespace rtwave
