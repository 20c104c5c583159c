// libFuzzer harness: a user's WGSL program through every check rtwave makes before the compiler sees
// it (trace/program_checks.h), against the wavefront's own parts. A crash, a sanitizer report or a
// stack overflow is a finding; gpu::ShaderError and rtwave::Error are the expected answers.
#include <cstddef>
#include <cstdint>
#include <string>

#include "rtwave/error.h"
#include "fuzz_wgsl_wgsl.h"
#include "trace/program_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source(reinterpret_cast<const char*>(data), size);
  static const std::vector<rtwave::ModulePart> parts = {
      {"rtwave/rt_scene.wgsl", rtwave::wgsl::rt_scene},     {"rtwave/rt_materials.wgsl", rtwave::wgsl::rt_materials},
      {"rtwave/rt_stages.wgsl", rtwave::wgsl::rt_stages},   {"rtwave/rt_lights.wgsl", rtwave::wgsl::rt_lights},
      {"rtwave/wavefront.wgsl", rtwave::wgsl::wavefront}};
  WGPULimits limits{};
  limits.maxBindGroups = 4;
  limits.maxBindingsPerBindGroup = 1000;
  limits.maxStorageBuffersPerShaderStage = 8;
  try {
    (void)rtwave::readDirectives(source, "fuzz.wgsl");
    const rtwave::ProgramText program(source, "fuzz.wgsl");
    rtwave::checkStageSignatures(program);
    rtwave::checkStageRules(program);
    (void)rtwave::parseUserBindings(program, limits, size % 2 == 0);
    rtwave::rejectRedeclarations(program, parts);
  } catch (const rtwave::Error&) {
  }
  return 0;
}
