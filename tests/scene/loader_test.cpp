#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "rtwave/error.h"
#include "rtwave/loaders.h"
#include "support/test_paths.h"

namespace rtwave {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test for the broken copies made at test time.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("rtwave-test-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeFile(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

// Loading must throw SceneError naming the file (and `expect`, when given); anything else fails.
void expectLoadError(const fs::path& file, const std::string& expect = {}) {
  try {
    Scene scene = loadScene(file.string());
    ADD_FAILURE() << file << " loaded (" << scene.instances.size() << " instances); expected an error";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << "the error does not name the file: " << what;
    if (!expect.empty()) EXPECT_NE(what.find(expect), std::string::npos) << what;
  }
}

TEST(GltfLoader, BoxTexturedCounts) {
  LoadWarnings warnings;
  const Scene scene = loadGltf(test::kBoxTextured, &warnings);
  EXPECT_EQ(scene.meshTriangleCount(), 12u);
  EXPECT_EQ(scene.instances.size(), 1u);
  EXPECT_EQ(scene.materials.size(), 1u);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.materials[0].baseColorTexture.index, 0);
  const Texture& tex = scene.textures[0];
  EXPECT_GT(tex.mips.size(), 1u);
  EXPECT_EQ(tex.mips.back().width, 1u);
  EXPECT_EQ(tex.mips.back().height, 1u);
  EXPECT_EQ(scene.meshes[0].uvs.size(), scene.meshes[0].positions.size());
  EXPECT_EQ(scene.meshes[0].normals.size(), scene.meshes[0].positions.size());
}

// 75,730 triangles in the meshes; 121,496 once its 82 nodes are instanced (shared/notes): 67 of those
// nodes carry a mesh.
TEST(GltfLoader, CylinderEngineCounts) {
  const Scene scene = loadGltf(test::kCylinderEngine);
  EXPECT_EQ(scene.meshTriangleCount(), 75730u);
  EXPECT_EQ(scene.instancedTriangleCount(), 121496u);
  EXPECT_EQ(scene.instances.size(), 67u);
  EXPECT_LT(scene.meshes.size(), scene.instances.size()) << "meshes used by several nodes must be shared";
  EXPECT_GT(scene.materials.size(), 1u);
}

TEST(GltfLoader, EmbeddedAndBinaryVariantsMatchTheSeparateFiles) {
  const Scene separate = loadGltf(test::kBoxTextured);
  for (const char* variant : {"glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf", "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"}) {
    const Scene other = loadGltf(test::kModels / variant);
    EXPECT_EQ(other.meshTriangleCount(), separate.meshTriangleCount()) << variant;
    ASSERT_EQ(other.textures.size(), 1u) << variant;
    EXPECT_EQ(other.textures[0].mips[0].rgba, separate.textures[0].mips[0].rgba) << variant;
  }
}

TEST(GltfLoader, MalformedFilesShippedByAssimpGiveErrors) {
  expectLoadError(test::kModels / "glTF2/IndexOutOfRange/IndexOutOfRange.gltf", "out of range");
  expectLoadError(test::kModels / "glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", "out of range");
  expectLoadError(test::kModels / "glTF2/MissingBin/BoxTextured.gltf");
  expectLoadError(test::kModels / "glTF2/SchemaFailures/sceneWrongType.gltf");
}

TEST(GltfLoader, RecursiveNodesDoNotHang) {
  // A node that is its own descendant: either a clear error or a bounded load, never a crash.
  try {
    loadGltf(test::kModels / "glTF2/RecursiveNodes/RecursiveNodes.gltf");
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("RecursiveNodes.gltf"), std::string::npos);
  }
}

TEST(GltfLoader, TruncatedBinaryGivesAnError) {
  TempDir dir;
  const std::string bytes = readFile(test::kCylinderEngine);
  for (size_t keep : {size_t(0), size_t(11), size_t(20), bytes.size() / 2, bytes.size() - 1}) {
    const fs::path cut = dir.path() / ("cut" + std::to_string(keep) + ".glb");
    writeFile(cut, bytes.substr(0, keep));
    expectLoadError(cut);
  }
}

TEST(GltfLoader, CorruptedCopiesNeverCrash) {
  TempDir dir;
  const std::string json = readFile(test::kBoxTextured);
  std::mt19937 rng(1234);
  fs::copy_file(test::kBoxTextured.parent_path() / "BoxTextured0.bin", dir.path() / "BoxTextured0.bin");
  fs::copy_file(test::kBoxTextured.parent_path() / "CesiumLogoFlat.png", dir.path() / "CesiumLogoFlat.png");
  for (int trial = 0; trial < 40; ++trial) {
    std::string broken = json;
    for (int k = 0; k < 4; ++k) broken[rng() % broken.size()] = char("{}[]\",:0-9x"[rng() % 11]);
    const fs::path file = dir.path() / ("broken" + std::to_string(trial) + ".gltf");
    writeFile(file, broken);
    try {
      loadGltf(file);  // some corruptions are harmless (inside a name): loading is fine then
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
}

TEST(GltfLoader, UnreadableImageIsNamed) {
  TempDir dir;
  fs::copy_file(test::kBoxTextured, dir.path() / "box.gltf");
  fs::copy_file(test::kBoxTextured.parent_path() / "BoxTextured0.bin", dir.path() / "BoxTextured0.bin");
  writeFile(dir.path() / "CesiumLogoFlat.png", "this is not a PNG");
  expectLoadError(dir.path() / "box.gltf", "CesiumLogoFlat.png");
}

TEST(GltfLoader, MissingBufferIsNamed) {
  TempDir dir;
  fs::copy_file(test::kBoxTextured, dir.path() / "box.gltf");
  expectLoadError(dir.path() / "box.gltf", "BoxTextured0.bin");
}

TEST(GltfLoader, NonTrianglePrimitivesAreSkippedWithAWarning) {
  TempDir dir;
  // Two primitives over the same three vertices: a triangle and a line strip.
  const std::string gltf = R"({
    "asset": {"version": "2.0"},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}, {"attributes": {"POSITION": 0}, "mode": 3}]}],
    "nodes": [{"mesh": 0}],
    "scenes": [{"nodes": [0]}],
    "scene": 0
  })";
  writeFile(dir.path() / "mixed.gltf", gltf);
  LoadWarnings warnings;
  const Scene scene = loadGltf(dir.path() / "mixed.gltf", &warnings);
  EXPECT_EQ(scene.meshTriangleCount(), 1u);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("not triangles"), std::string::npos) << warnings.messages[0];
  ASSERT_EQ(scene.meshes[0].normals.size(), 3u) << "missing normals are computed";
  EXPECT_FLOAT_EQ(std::abs(scene.meshes[0].normals[0].z), 1.0f);
}

TEST(GltfLoader, TheFilesCameraIsTheScenesCamera) {
  // Cameras.gltf: a perspective camera (yfov 0.7 rad) at (0.5, 0.5, 3) looking down -Z.
  const Scene s = loadGltf(test::kModels / "glTF2/cameras/Cameras.gltf");
  EXPECT_NEAR(s.camera.eye.x, 0.5f, 1e-6f);
  EXPECT_NEAR(s.camera.eye.y, 0.5f, 1e-6f);
  EXPECT_NEAR(s.camera.eye.z, 3.0f, 1e-6f);
  const Vec3 forward = normalize(s.camera.target - s.camera.eye);
  EXPECT_NEAR(forward.z, -1.0f, 1e-6f);
  EXPECT_NEAR(s.camera.up.y, 1.0f, 1e-6f);
  EXPECT_NEAR(s.camera.fovYDegrees, 0.7f * 180.0f / 3.14159265f, 1e-4f);
  // The file gives no target: it sits on the view axis at the depth of the scene's middle, where a
  // thin lens focuses by default.
  const Aabb bounds = s.worldBounds();
  EXPECT_NEAR(length(s.camera.target - s.camera.eye), dot((bounds.lo + bounds.hi) * 0.5f - s.camera.eye, forward), 1e-4f);
  EXPECT_GT(length(s.camera.target - s.camera.eye), 2.0f);
}

// A one-triangle glTF with `material` as its only material and COLOR_0, the buffer inline.
std::string triangleGltf(const std::string& material, const std::string& extensionsUsed = "") {
  // Positions (3 x VEC3 float), then COLOR_0 (3 x VEC4 float): 36 + 48 bytes, base64 below.
  const float data[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0.5f, 0, 1, 0, 1, 0, 0, 1, 0.25f};
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  for (size_t i = 0; i < sizeof data; i += 3) {
    const uint32_t n = uint32_t(bytes[i]) << 16 | uint32_t(i + 1 < sizeof data ? bytes[i + 1] : 0) << 8 |
                       uint32_t(i + 2 < sizeof data ? bytes[i + 2] : 0);
    b64 += alphabet[n >> 18 & 63];
    b64 += alphabet[n >> 12 & 63];
    b64 += i + 1 < sizeof data ? alphabet[n >> 6 & 63] : '=';
    b64 += i + 2 < sizeof data ? alphabet[n & 63] : '=';
  }
  return R"({"asset":{"version":"2.0"},)" + extensionsUsed + R"("scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"COLOR_0":1},"material":0}]}],
"materials":[)" + material + R"(],
"buffers":[{"byteLength":84,"uri":"data:application/octet-stream;base64,)" + b64 + R"("}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":48}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
             {"bufferView":1,"componentType":5126,"count":3,"type":"VEC4"}]})";
}

Scene loadGltfText(const std::string& text, LoadWarnings* warnings = nullptr) {
  return loadGltfFromMemory({reinterpret_cast<const uint8_t*>(text.data()), text.size()}, "test.gltf", warnings);
}

TEST(GltfLoader, MetallicRoughnessEmissionAndVertexColoursAreRead) {
  LoadWarnings warnings;
  const Scene s = loadGltfText(triangleGltf(R"({"pbrMetallicRoughness":{"baseColorFactor":[0.5,0.6,0.7,1],
    "metallicFactor":0.25,"roughnessFactor":0.75},"emissiveFactor":[1,0.5,0.25],
    "extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":4},"EXT_materials_made_up":{}}})"),
                               &warnings);
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_FLOAT_EQ(m.metallic, 0.25f);
  EXPECT_FLOAT_EQ(m.roughness, 0.75f);
  EXPECT_FLOAT_EQ(m.specular, 1.0f) << "glTF materials have the dielectric specular layer";
  EXPECT_FLOAT_EQ(m.emissive.x, 4.0f);
  EXPECT_FLOAT_EQ(m.emissive.y, 2.0f);
  EXPECT_FLOAT_EQ(m.emissive.z, 1.0f);
  ASSERT_EQ(s.meshes[0].colors.size(), 3u);
  EXPECT_FLOAT_EQ(s.meshes[0].colors[2].w, 0.25f);
  EXPECT_FLOAT_EQ(s.meshes[0].colors[1].y, 1.0f);
  size_t named = 0;
  for (const std::string& w : warnings.messages) named += w.find("EXT_materials_made_up") != std::string::npos;
  EXPECT_EQ(named, 1u) << "an unsupported material extension is named once";
}

TEST(GltfLoader, PunctualLightsArePlacedByTheirNodes) {
  std::string text = triangleGltf("{}");
  // Two lights on two nodes under the mesh's node: a spot turned to point along -Y, a point moved up.
  const std::string nodes = R"("nodes":[{"mesh":0,"children":[1,2]},
    {"rotation":[-0.7071068,0,0,0.7071068],"extensions":{"KHR_lights_punctual":{"light":0}}},
    {"translation":[0,3,0],"extensions":{"KHR_lights_punctual":{"light":1}}}],
  "extensions":{"KHR_lights_punctual":{"lights":[
    {"type":"spot","color":[1,0.5,0.25],"intensity":4,"spot":{"innerConeAngle":0.2,"outerConeAngle":0.4}},
    {"type":"point","intensity":2,"range":5}]}},)";
  text.replace(text.find(R"("nodes":[{"mesh":0}],)"), std::string(R"("nodes":[{"mesh":0}],)").size(), nodes);
  const Scene s = loadGltfText(text);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].type, PunctualLight::Type::Spot);
  EXPECT_NEAR(s.lights[0].direction.y, -1.0f, 1e-5f);
  EXPECT_FLOAT_EQ(s.lights[0].intensity.y, 2.0f);
  EXPECT_FLOAT_EQ(s.lights[0].outerConeAngle, 0.4f);
  EXPECT_EQ(s.lights[1].type, PunctualLight::Type::Point);
  EXPECT_FLOAT_EQ(s.lights[1].position.y, 3.0f);
  EXPECT_FLOAT_EQ(s.lights[1].range, 5.0f);
}

TEST(ObjLoader, SpiderLoadsWithItsTextures) {
  LoadWarnings warnings;
  const Scene scene = loadObj(test::kSpiderObj, &warnings);
  EXPECT_EQ(scene.meshTriangleCount(), 1368u);
  EXPECT_EQ(scene.instances.size(), 1u);
  EXPECT_GE(scene.materials.size(), 5u);
  // Its MTL names the textures with Windows paths (".\\SpiderTex.jpg"); all five are found.
  EXPECT_EQ(scene.textures.size(), 5u);
}

TEST(ObjLoader, MissingTextureIsAWarning) {
  TempDir dir;
  writeFile(dir.path() / "tex.mtl", "newmtl painted\nKd 1 0 0\nmap_Kd missing.png\n");
  writeFile(dir.path() / "tex.obj", "mtllib tex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl painted\nf 1 2 3\n");
  LoadWarnings warnings;
  const Scene scene = loadObj(dir.path() / "tex.obj", &warnings);
  EXPECT_EQ(scene.materials[0].baseColorTexture.index, -1);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("missing.png"), std::string::npos) << warnings.messages[0];
}

TEST(ObjLoader, MtlMapsOntoTheMetallicRoughnessModel) {
  const char* obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl shiny\nf 1 2 3\nusemtl matte\nf 1 3 2\n";
  const char* mtl = "newmtl shiny\nKd 0.5 0.4 0.3\nKs 0.6 0.3 0.3\nNs 98\nKe 1 2 3\n"
                    "newmtl matte\nKd 0.2 0.2 0.2\nKs 0 0 0\nNs 10\n";
  const Scene s = loadObjFromMemory(obj, mtl, "test.obj");
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& shiny = s.materials[0].name == "shiny" ? s.materials[0] : s.materials[1];
  const Material& matte = s.materials[0].name == "shiny" ? s.materials[1] : s.materials[0];
  EXPECT_FLOAT_EQ(shiny.baseColorFactor.y, 0.4f);
  EXPECT_FLOAT_EQ(shiny.specular, 0.4f) << "the mean of Ks";
  EXPECT_NEAR(shiny.roughness, std::sqrt(std::sqrt(2.0f / 100.0f)), 1e-6f) << "alpha = sqrt(2 / (Ns + 2))";
  EXPECT_FLOAT_EQ(shiny.emissive.z, 3.0f);
  EXPECT_FLOAT_EQ(shiny.metallic, 0.0f);
  EXPECT_FLOAT_EQ(matte.specular, 0.0f) << "Ks 0 0 0 is a Lambertian diffuse";
}

TEST(GltfLoader, FernAssetHasAlphaMaskedFrondsAndItsCamera) {
  const Scene s = loadGltf(fs::path(RTWAVE_SOURCE_DIR) / "examples/assets/fern.gltf");
  bool masked = false;
  for (const Material& m : s.materials) masked = masked || (m.alphaMode == AlphaMode::Mask && m.baseColorTexture.present());
  EXPECT_TRUE(masked);
  EXPECT_NEAR(s.camera.eye.z, 4.2f, 1e-5f) << "the file's camera";
}

TEST(ObjLoader, BrokenFilesGiveErrors) {
  TempDir dir;
  writeFile(dir.path() / "bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expectLoadError(dir.path() / "bad_index.obj");
  writeFile(dir.path() / "empty.obj", "# nothing\n");
  expectLoadError(dir.path() / "empty.obj", "no faces");
  expectLoadError(dir.path() / "missing.obj", "no such file");
}

TEST(Scenes, UnknownNamesAndBadCubeCountsAreErrors) {
  EXPECT_THROW(loadScene("cubes:0"), SceneError);
  EXPECT_THROW(loadScene("cubes:65"), SceneError);
  EXPECT_THROW(loadScene("cubes:8x"), SceneError);
  EXPECT_THROW(loadScene("no-such-scene"), SceneError);
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

TEST(GltfLoader, RequiredExtensionsRtwaveLacksAreRefusedByName) {
  const std::string gltf = R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_texture_basisu", "KHR_texture_transform"],
    "extensionsRequired": ["KHR_texture_transform", "KHR_texture_basisu", "EXT_made_up"],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}]})";
  try {
    (void)loadGltfFromMemory({reinterpret_cast<const uint8_t*>(gltf.data()), gltf.size()}, "required.gltf");
    ADD_FAILURE() << "loaded a file that requires extensions rtwave lacks";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("required.gltf: the file requires the glTF extensions KHR_texture_basisu, EXT_made_up,"),
              std::string::npos)
        << e.what();
  }
}

TEST(GltfLoader, AnimationsThatAreNotPlayedAreNamed) {
  // simple_skin plays whole: nothing to warn about.
  LoadWarnings warnings;
  Scene skin = loadGltf(test::kModels / "glTF2/simple_skin/simple_skin.gltf", &warnings);
  EXPECT_TRUE(warnings.messages.empty()) << warnings.messages.front();
  EXPECT_TRUE(skin.animation.unplayable.empty());
  // A channel rtwave cannot play is named, in the warnings and in what `info` lists.
  std::ifstream in(RTWAVE_SOURCE_DIR "/tests/data/khronos/AnimatedTriangle.gltf");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("\"path\" : \"rotation\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 20, "\"path\" : \"pointer\"");
  LoadWarnings pointer;
  const Scene scene = loadGltfFromMemory({reinterpret_cast<const uint8_t*>(text.data()), text.size()}, "pointer.gltf", &pointer);
  ASSERT_EQ(scene.animation.unplayable.size(), 1u);
  EXPECT_NE(scene.animation.unplayable[0].find("animates \"pointer\", which rtwave does not play"), std::string::npos)
      << scene.animation.unplayable[0];
  ASSERT_FALSE(pointer.messages.empty());
  EXPECT_NE(pointer.messages[0].find("pointer.gltf: animation 0 channel 0"), std::string::npos) << pointer.messages[0];
}

}  // namespace
}  // namespace rtwave
