// A user's own .wgsl program run from the tool: the depth it gets, the warnings when rays are lost, and
// stage misuse reported at the user's line.
#include <gtest/gtest.h>

#include <stb_image.h>

#include <fstream>

#include "cli/cli_support.h"

namespace rtwave {
namespace {

// A one-bounce program: the camera ray's hit emits a ray along the normal; only what reaches the sky
// is seen, so with a single round the image is black.
const char* kBounceProgram = R"(struct Payload { weight: vec3f, }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(vec3f(1.0))); }
fn closesthit(payload: Payload, hit: RtHit) {
  if (rtBounce() == 0u) {
    rtEmitRay(rtRay(rtOffsetRayOrigin(hit.position, hit.geometricNormal), hit.geometricNormal), Payload(payload.weight * 0.5));
  }
}
fn miss(payload: Payload, ray: RtRayDesc) { if (rtBounce() > 0u) { rtAccumulate(payload.weight); } }
)";

// Mean of the red channel of a PNG (0..255), -1 when it cannot be read.
double meanRed(const std::string& file) {
  int w = 0, h = 0, c = 0;
  unsigned char* px = stbi_load(file.c_str(), &w, &h, &c, 4);
  if (px == nullptr) return -1;
  double sum = 0;
  for (int i = 0; i < w * h; ++i) sum += px[i * 4];
  stbi_image_free(px);
  return sum / (w * h);
}

TEST_F(Cli, AUserProgramGetsEnoughRoundsForABounceByDefault) {
  std::ofstream(path("bounce.wgsl")) << kBounceProgram;
  const Result r = run("render cubes:2 --program " + path("bounce.wgsl") + " --size 48x32 -o " + path("b.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_GT(meanRed(path("b.png")), 5.0) << "the bounce rays were never traced\n" << r.output;
  EXPECT_EQ(r.output.find("dropped"), std::string::npos) << r.output;
}

TEST_F(Cli, DroppedRaysPastTheLastRoundGiveOneWarningWithTheCount) {
  // Every hit emits a continuation, so the last round's rays are always dropped: 48x32 of them at
  // most (rays that miss emit nothing).
  std::ofstream(path("endless.wgsl")) << "// rtwave: max-depth 2\n"
      "struct Payload { w: f32, }\n"
      "fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(1.0)); }\n"
      "fn closesthit(payload: Payload, hit: RtHit) {\n"
      "  rtEmitRay(rtRay(rtOffsetRayOrigin(hit.position, -hit.rayDirection), -hit.rayDirection), payload);\n"
      "}\n"
      "fn miss(payload: Payload, ray: RtRayDesc) { rtAccumulate(vec3f(payload.w)); }\n";
  const Result r = run("render cubes:2 --program " + path("endless.wgsl") + " --size 48x32 -o " + path("e.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string phrase = "rays emitted in the last round (2) were dropped";
  const size_t at = r.output.find(phrase);
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("were dropped", at + phrase.size()), std::string::npos) << "one warning, not one per frame\n" << r.output;
  // The count precedes the phrase: "endless.wgsl: N rays emitted".
  const size_t colon = r.output.rfind(": ", at);
  const long count = std::stol(r.output.substr(colon + 2, at - colon - 2));
  EXPECT_GT(count, 0);
  EXPECT_LE(count, 48 * 32);
}

TEST_F(Cli, AProgramDeclaresItsDepthAndTheOptionOverridesIt) {
  std::ofstream(path("one.wgsl")) << "// rtwave: max-depth 1\n" << kBounceProgram;
  Result r = run("render cubes:2 --program " + path("one.wgsl") + " --size 48x32 -o " + path("one.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("rays emitted in the last round (1) were dropped"), std::string::npos) << r.output;
  EXPECT_EQ(meanRed(path("one.png")), 0.0) << "one round: the bounce is never traced";
  r = run("render cubes:2 --program " + path("one.wgsl") + " --max-depth 2 --size 48x32 -o " + path("two.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_GT(meanRed(path("two.png")), 5.0) << r.output;
}

TEST_F(Cli, ABadDepthLineIsAnErrorAtItsLine) {
  for (const char* line : {"// rtwave: max-depth 0", "// rtwave: max-depth 65", "// rtwave: max-depth two"}) {
    std::ofstream(path("p.wgsl")) << "\n" << line << "\n" << kBounceProgram;
    const Result r = run("render triangle --program " + path("p.wgsl") + " --size 8x8 -o " + path("p.png"));
    EXPECT_EQ(r.exitCode, 1) << line << "\n" << r.output;
    EXPECT_NE(r.output.find("p.wgsl:2: "), std::string::npos) << line << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << r.output;
  }
}

TEST_F(Cli, StageMisuseIsACompileErrorAtTheUsersLine) {
  const struct {
    const char* name;
    std::string source;
    std::string where;  // file:line:column
    std::string what;
  } cases[] = {
      {"emit_in_raygen.wgsl",
       "struct Payload { w: f32, }\nfn raygen() {\n  rtEmitRay(rtCameraRay(vec2f(0.5)), Payload(1.0));\n}\n"
       "fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0)); }\nfn miss(p: Payload, r: RtRayDesc) {}\n",
       "emit_in_raygen.wgsl:3:3: error: ", "rtEmitRay is called in raygen"},
      {"through_helper.wgsl",
       "struct Payload { w: f32, }\nfn start(p: Payload) {\n    rtEmitRay(rtCameraRay(vec2f(0.5)), p);\n}\n"
       "fn raygen() { start(Payload(1.0)); }\nfn closesthit(p: Payload, hit: RtHit) {}\nfn miss(p: Payload, r: RtRayDesc) {}\n",
       "through_helper.wgsl:3:5: error: ", "rtEmitRay is called in raygen through start"},
      {"primary_in_hit.wgsl",
       "struct Payload { w: f32, }\nfn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(1.0)); }\n"
       "fn closesthit(p: Payload, hit: RtHit) { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), p); }\nfn miss(p: Payload, r: RtRayDesc) {}\n",
       "primary_in_hit.wgsl:3:41: error: ", "rtEmitPrimaryRay is called in closesthit"},
      {"accumulate_in_resolve.wgsl",
       "struct Payload { w: f32, }\nfn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(1.0)); }\n"
       "fn closesthit(p: Payload, hit: RtHit) {}\nfn miss(p: Payload, r: RtRayDesc) {}\n"
       "fn resolve(radiance: vec3f, pixel: vec2u) -> vec4f {\n  rtAccumulate(radiance);\n  return vec4f(radiance, 1.0);\n}\n",
       "accumulate_in_resolve.wgsl:6:3: error: ", "rtAccumulate is called in resolve"},
  };
  for (const auto& c : cases) {
    std::ofstream(path(c.name)) << c.source;
    const Result r = run("render triangle --program " + path(c.name) + " --size 8x8 -o " + path("x.png"));
    EXPECT_EQ(r.exitCode, 1) << c.name << "\n" << r.output;
    EXPECT_NE(r.output.find(c.where + c.what), std::string::npos) << c.name << "\n" << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << c.name << "\n" << r.output;
  }
  // A call inside a comment, or a stage's rule in a function no stage reaches, is not misuse.
  std::ofstream(path("fine.wgsl")) << "struct Payload { w: f32, }\n"
      "fn unused(p: Payload) { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), p); }\n"
      "fn raygen() { /* rtEmitRay(x, y) */ rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(1.0)); }  // rtEmitRay(\n"
      "fn closesthit(p: Payload, hit: RtHit) { rtAccumulate(vec3f(1.0)); }\nfn miss(p: Payload, r: RtRayDesc) {}\n";
  const Result r = run("render triangle --program " + path("fine.wgsl") + " --size 8x8 -o " + path("x.png"));
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

TEST_F(Cli, ARaygenThatEmitsNothingIsWarnedAbout) {
  std::ofstream(path("quiet.wgsl")) << "struct Payload { w: f32, }\nfn raygen() { rtAccumulate(vec3f(0.5)); }\n"
      "fn closesthit(p: Payload, hit: RtHit) {}\nfn miss(p: Payload, r: RtRayDesc) {}\n";
  const Result r = run("render triangle --program " + path("quiet.wgsl") + " --size 8x8 -o " + path("x.png"));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("raygen emitted no rays"), std::string::npos) << r.output;
}

// rtCamera() is the frame's camera: a ray built from it equals rtCameraRay's.
TEST_F(Cli, ACameraRayBuiltFromRtCameraIsRtCameraRay) {
  std::ofstream(path("camera.wgsl")) << R"(struct Payload { w: f32, }
fn raygen() {
  let c = rtCamera();
  let id = vec2f(rtLaunchId());
  let size = vec2f(rtLaunchSize());
  let sx = 2.0 * (id.x + 0.5) / size.x - 1.0;
  let sy = 1.0 - 2.0 * (id.y + 0.5) / size.y;
  let d = normalize(c.forward + c.right * (sx * c.tanHalfFov * c.aspect) + c.up * (sy * c.tanHalfFov));
  let r = rtCameraRay(vec2f(0.5));
  rtAccumulate(vec3f(length(d - r.direction) * 1e5, length(c.eye - r.origin) * 1e5, abs(dot(c.up, c.forward)) * 1e5));
}
fn closesthit(p: Payload, hit: RtHit) {}
fn miss(p: Payload, r: RtRayDesc) {}
)";
  const Result r = run("render cubes:2 --program " + path("camera.wgsl") + " --camera 1,2,9,0.5,0,0,50 --size 24x16 -o " + path("c.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> px = readPfm(path("c.pfm"), w, h);
  ASSERT_EQ(px.size(), size_t(24 * 16 * 3));
  for (size_t i = 0; i < px.size(); ++i) EXPECT_LT(px[i], 1.0f) << "value " << i % 3 << " of pixel " << i / 3;
}

// Inline ray queries work in closesthit: the camera ray traced again from there finds the same hit,
// and a shadow ray with rtTraceAny agrees with one traced through the pipeline.
TEST_F(Cli, InlineRayQueriesWorkInClosestHit) {
  std::ofstream(path("query.wgsl")) << R"(struct Payload { w: f32, }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(0.0)); }
fn closesthit(p: Payload, hit: RtHit) {
  let again = rtTraceClosest(rtRay(hit.rayOrigin, hit.rayDirection));
  let same = again.instance == hit.instance && again.primitive == hit.primitive && abs(again.t - hit.t) <= 1e-5 * hit.t;
  let up = rtRay(rtOffsetRayOrigin(hit.position, hit.geometricNormal), vec3f(0.0, 1.0, 0.0));
  rtAccumulate(vec3f(select(0.0, 1.0, same), select(1.0, 0.0, rtTraceAny(up)), 0.0));
}
fn miss(p: Payload, r: RtRayDesc) { rtAccumulate(vec3f(1.0, 0.0, 1.0)); }
)";
  const Result r = run("render cubes:3 --program " + path("query.wgsl") + " --size 48x32 -o " + path("q.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  int w = 0, h = 0;
  const std::vector<float> px = readPfm(path("q.pfm"), w, h);
  ASSERT_EQ(px.size(), size_t(48 * 32 * 3));
  size_t hits = 0, lit = 0, shadowed = 0;
  for (size_t i = 0; i < px.size(); i += 3) {
    if (px[i + 2] == 1.0f) continue;  // a miss
    ++hits;
    EXPECT_EQ(px[i], 1.0f) << "rtTraceClosest from closesthit found another hit at pixel " << i / 3;
    (px[i + 1] == 1.0f ? lit : shadowed)++;
  }
  EXPECT_GT(hits, 200u);
  EXPECT_GT(lit, 0u) << "every upward ray was occluded";
  EXPECT_GT(shadowed, 0u) << "no upward ray was occluded: rtTraceAny found nothing";
}

}  // namespace
}  // namespace rtwave
