// The checks on a user's program that run before the compiler (no GPU): each mistake reported at the
// user's line and column, and hostile programs (huge lines, long call chains, deep nesting) refused in
// time linear in their size, with no recursion to overflow the stack.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "programs/builtin_programs.h"
#include "rtwave/error.h"
#include "rtwave/gpu/shader.h"
#include "rtwave_wgsl.h"
#include "trace/program_checks.h"

namespace rtwave {
namespace {

const std::string kStages = R"(struct Payload { w: f32, }
fn raygen() { rtEmitPrimaryRay(rtCameraRay(vec2f(0.5)), Payload(1.0)); }
fn closesthit(payload: Payload, hit: RtHit) { rtAccumulate(vec3f(payload.w)); }
fn miss(payload: Payload, ray: RtRayDesc) { }
)";

std::vector<ModulePart> parts() {
  return {{"rtwave/rt_scene.wgsl", wgsl::rt_scene}, {"rtwave/rt_materials.wgsl", wgsl::rt_materials},
          {"rtwave/rt_stages.wgsl", wgsl::rt_stages}, {"rtwave/rt_lights.wgsl", wgsl::rt_lights},
          {"rtwave/wavefront.wgsl", wgsl::wavefront}};
}

WGPULimits limits() {
  WGPULimits l{};
  l.maxBindGroups = 4;
  l.maxBindingsPerBindGroup = 1000;
  l.maxStorageBuffersPerShaderStage = 10;
  return l;
}

// Every check a WavefrontProgram makes before compiling.
void checkAll(const std::string& source, bool allowUserBindings = true) {
  const ProgramText program(source, "user.wgsl");
  (void)readDirectives(source, "user.wgsl");
  checkStageSignatures(program);
  checkStageRules(program);
  (void)parseUserBindings(program, limits(), allowUserBindings);
  rejectRedeclarations(program, parts());
}

// The checks must throw gpu::ShaderError at `line` (and `column`, when given) of user.wgsl, saying `expect`.
void expectAt(const std::string& source, size_t line, const std::string& expect, size_t column = 0, bool allowUserBindings = true) {
  try {
    checkAll(source, allowUserBindings);
    ADD_FAILURE() << "no error; expected \"" << expect << "\" at line " << line;
  } catch (const gpu::ShaderError& e) {
    ASSERT_EQ(e.messages().size(), 1u) << e.what();
    const gpu::ShaderMessage& m = e.messages()[0];
    EXPECT_EQ(m.file, "user.wgsl") << e.what();
    EXPECT_EQ(m.line, line) << e.what();
    if (column != 0) EXPECT_EQ(m.column, column) << e.what();
    EXPECT_NE(m.text.find(expect), std::string::npos) << e.what();
  }
}

void expectDirectiveError(const std::string& source, const std::string& expect) {
  try {
    (void)readDirectives(source, "user.wgsl");
    ADD_FAILURE() << "no error; expected \"" << expect << "\"";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
  }
}

double secondsFor(const std::function<void()>& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(ProgramChecks, TheBuiltInProgramsPass) {
  for (const BuiltinProgram& p : builtinPrograms()) {
    SCOPED_TRACE(p.name);
    EXPECT_NO_THROW(checkAll(std::string(p.source)));
  }
  EXPECT_NO_THROW(checkAll(kStages));
}

TEST(ProgramChecks, AHugeIdentifierOrLineIsNoProblem) {
  const std::string name(50000, 'a');
  const std::string line = "const " + name + " = 1.0;\nconst b = " + std::string(50000, '(') + "1.0" + std::string(50000, ')') + ";\n";
  EXPECT_LT(secondsFor([&] { EXPECT_NO_THROW(checkAll(line + kStages)); }), 2.0);
}

TEST(ProgramChecks, LongCallChainsAreRefusedAtTheUsersLine) {
  for (size_t n : {20000u, 5000u, 70u}) {
    SCOPED_TRACE(n);
    std::string chain;
    for (size_t i = 0; i < n; ++i) chain += "fn g" + std::to_string(i) + "() -> f32 { return g" + std::to_string(i + 1) + "(); }\n";
    chain += "fn g" + std::to_string(n) + "() -> f32 { return 1.0; }\n";
    // At the call that goes one deeper than the limit: fn g63 calls g64.
    EXPECT_LT(secondsFor([&] { expectAt(chain + kStages, 64, "calls nest more than 64 deep from fn g0"); }), 5.0);
  }
  std::string ok;
  for (size_t i = 0; i < 60; ++i) ok += "fn g" + std::to_string(i) + "() -> f32 { return g" + std::to_string(i + 1) + "(); }\n";
  ok += "fn g60() -> f32 { return 1.0; }\n";
  EXPECT_NO_THROW(checkAll(ok + kStages));
}

TEST(ProgramChecks, RecursionIsRefusedAtTheCall) {
  expectAt("fn a() -> f32 { return b(); }\nfn b() -> f32 {\n  return a();\n}\n" + kStages, 3, "recursion: a -> b -> a", 10);
}

TEST(ProgramChecks, DeeplyNestedBracesAreNoProblem) {
  const std::string nested = "fn deep() { " + std::string(20000, '{') + std::string(20000, '}') + " }\n";
  EXPECT_NO_THROW(checkAll(nested + kStages));
}

TEST(ProgramChecks, UnbalancedBracketsAreReportedInTheUsersFile) {
  expectAt(kStages + "fn extra() {\n  let x = 1.0;\n", 5, "never closed", 12);
  expectAt("fn a() { }\n}\n" + kStages, 2, "closes nothing", 1);
  expectAt("fn a() { let x = (1.0; }\n" + kStages, 1, "does not match the '(' opened on line 1", 24);
}

TEST(ProgramChecks, InvalidUtf8IsReportedAtItsByte) {
  expectAt(kStages + "// caf\xe9 au lait\n", 5, "not UTF-8", 7);
}

TEST(ProgramChecks, DirectivesThatDoNotParseAreErrorsAtTheirLine) {
  expectDirectiveError("// rtwave: max-depth2\n" + kStages, "user.wgsl:1: ");
  expectDirectiveError("\n// rtwave: max-depths 2\n" + kStages, "user.wgsl:2: \"// rtwave: max-depths 2\" is not a directive");
  expectDirectiveError(kStages + "fn f() {} // rtwave: max-depth 2\n", "user.wgsl:5: \"// rtwave:\" lines must stand alone");
  expectDirectiveError("// rtwave: max-depth 0\n", "from 1 to 64");
  EXPECT_EQ(readDirectives("  // rtwave: max-depth 3\n" + kStages, "user.wgsl").maxDepth, 3u);
  EXPECT_EQ(readDirectives("/* // rtwave: max-depth 3 */\n" + kStages, "user.wgsl").maxDepth, std::nullopt) << "inside a block comment";
  EXPECT_EQ(readDirectives("// a comment that mentions rtwave: max-depth 3\n" + kStages, "user.wgsl").maxDepth, std::nullopt);
  const ProgramDirectives both = readDirectives("// rtwave: max-depth 6\n// rtwave: min-depth 2\n" + kStages, "user.wgsl");
  EXPECT_EQ(both.maxDepth, 6u);
  EXPECT_EQ(both.minDepth, 2u);
  expectDirectiveError("// rtwave: max-depth 2\n// rtwave: min-depth 3\n", "user.wgsl:2: min-depth 3 is over the program's max-depth 2");
}

TEST(ProgramChecks, ShadowingABuiltInRtwaveUsesIsReportedAtTheUsersDeclaration) {
  expectAt(kStages + "fn dot(a: vec3f, b: vec3f) -> f32 { return 0.0; }\n", 5, "\"dot\" shadows the WGSL built-in", 4);
  expectAt(kStages + "fn max(a: f32, b: f32) -> f32 { return a; }\n", 5, "\"max\" shadows");
  expectAt(kStages + "fn f32(a: u32) -> u32 { return a; }\n", 5, "\"f32\" shadows");
  expectAt(kStages + "struct vec3f { x: f32, }\n", 5, "\"vec3f\" shadows", 8);
  EXPECT_NO_THROW(checkAll(kStages + "fn myDot(a: vec3f, b: vec3f) -> f32 { return dot(a, b); }\n"));
}

TEST(ProgramChecks, ReservedNamesAreFoundWhereverTheDeclarationStarts) {
  expectAt(kStages + "@group(3) @binding(0) var<storage, read> rtScene: array<u32>;\n", 5, "declared by rtwave", 42);
  expectAt(kStages + "fn rtAccumulate(c: vec3f) { }\n", 5, "declared by rtwave");
}

TEST(ProgramChecks, WrongStageSignaturesAreReportedAtTheStage) {
  expectAt("struct Payload { w: f32, }\nfn raygen() { }\nfn closesthit(hit: RtHit) { }\nfn miss(payload: Payload, ray: RtRayDesc) { }\n",
           3, "closesthit stage must be declared as fn closesthit(payload: Payload, hit: RtHit), not fn closesthit(hit: RtHit)", 4);
  expectAt("struct Payload { w: f32, }\nfn raygen() { }\nfn closesthit(p: Payload, h: RtHit) { }\nfn miss(...) { }\n", 4,
           "miss stage must be declared as");
  expectAt(kStages + "fn resolve(c: vec3f, p: vec2u) -> vec3f { return c; }\n", 5, "resolve stage must be declared");
  EXPECT_NO_THROW(checkAll(kStages + "fn resolve(c: vec3<f32>, p: vec2<u32>) -> vec4<f32> { return vec4f(c, 1.0); }\n"));
}

TEST(ProgramChecks, PayloadsThatCannotLiveInABufferAreReportedAtTheMember) {
  const std::string stages = kStages.substr(kStages.find('\n') + 1);
  expectAt("struct Payload {\n  w: f32,\n  n: atomic<u32>,\n}\n" + stages, 3, "Payload member \"n\" is an atomic", 3);
  expectAt("struct Payload {\n  w: f32,\n  list: array<f32>,\n}\n" + stages, 3, "runtime-sized array");
  expectAt("struct Payload {\n  w: f32,\n  hit: bool,\n}\n" + stages, 3, "a bool");
  expectAt("struct Inner { n: atomic<i32>, }\nstruct Payload {\n  w: f32,\n  i: Inner,\n}\n" + stages, 1,
           "struct Inner (held by Payload) member \"n\" is an atomic");
  EXPECT_NO_THROW(checkAll("struct Payload { w: f32, a: array<vec4f, 2>, }\n" + stages));
}

TEST(ProgramChecks, Group3BindingsAreAnErrorWhereNothingFillsThem) {
  const std::string program = kStages + "@group(3) @binding(0)\nvar<storage, read> table: array<f32>;\n";
  EXPECT_NO_THROW(checkAll(program));
  expectAt(program, 5, "the rtwave tool cannot fill", 1, /*allowUserBindings=*/false);
}

}  // namespace
}  // namespace rtwave
