#include "rtwave/gpu/shader.h"

#include <sstream>

#include "gpu/strings.h"

namespace rtwave::gpu {

namespace {

std::string lineOf(std::string_view text, uint64_t line) {
  uint64_t current = 1;
  size_t start = 0;
  while (current < line) {
    size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) return {};
    start = nl + 1;
    ++current;
  }
  size_t end = text.find('\n', start);
  return std::string(text.substr(start, end == std::string_view::npos ? text.size() - start : end - start));
}

// A compiler message's first non-empty line. Tint's are one line; Naga's (Firefox) open with a newline
// and go on with its own excerpt of the generated module, whose line numbers are not the user's (the
// message's location, mapped, stands for them).
std::string firstLine(std::string_view text) {
  const size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos) return {};
  text = text.substr(start);
  text = text.substr(0, text.find('\n'));
  while (!text.empty() && (text.back() == ' ' || text.back() == '\r')) text.remove_suffix(1);
  return std::string(text);
}

ShaderMessage::Kind kindOf(WGPUCompilationMessageType type) {
  switch (type) {
    case WGPUCompilationMessageType_Warning: return ShaderMessage::Kind::Warning;
    case WGPUCompilationMessageType_Info: return ShaderMessage::Kind::Info;
    default: return ShaderMessage::Kind::Error;
  }
}

}  // namespace

ShaderModuleHandle createShaderModule(const Device& device, std::string_view wgsl, std::string_view label,
                                      const SourceMapper& mapper, std::vector<ShaderMessage>* warnings) {
  WGPUShaderSourceWGSL source{};
  source.chain.sType = WGPUSType_ShaderSourceWGSL;
  source.code = toView(wgsl);
  WGPUShaderModuleDescriptor desc{};
  desc.nextInChain = &source.chain;
  desc.label = toView(label);

  struct Collected {
    std::vector<ShaderMessage> messages;
    std::string_view wgsl;
    std::string label;
    const SourceMapper* mapper;
  } collected{{}, wgsl, std::string(label), &mapper};
  WGPUCompilationInfoCallbackInfo callback{};
  callback.mode = WGPUCallbackMode_AllowProcessEvents;
  callback.callback = [](WGPUCompilationInfoRequestStatus status, const WGPUCompilationInfo* info,
                         void* userdata, void*) {
    if (status != WGPUCompilationInfoRequestStatus_Success || info == nullptr) return;
    auto* c = static_cast<Collected*>(userdata);
    for (size_t i = 0; i < info->messageCount; ++i) {
      const WGPUCompilationMessage& raw = info->messages[i];
      ShaderMessage m;
      m.kind = kindOf(raw.type);
      m.text = firstLine(toString(raw.message));
      m.column = raw.linePos;
      if (raw.lineNum > 0 && *c->mapper) {
        SourceLocation where = (*c->mapper)(raw.lineNum);
        m.file = where.file;
        m.line = where.line;
        m.sourceLine = where.lineText;
      } else {
        m.file = c->label;
        m.line = raw.lineNum;
        if (raw.lineNum > 0) m.sourceLine = lineOf(c->wgsl, raw.lineNum);
      }
      c->messages.push_back(std::move(m));
    }
  };
  callback.userdata1 = &collected;

  // The compilation info carries the located messages; the error scope keeps Dawn's own, unlocated
  // copy of the error out of the uncaptured-error queue (it is used only if the info has none).
  ShaderModuleHandle module;
  const std::string scopeError = device.scopedError([&] {
    module = ShaderModuleHandle(wgpuDeviceCreateShaderModule(device.get(), &desc));
    device.wait(wgpuShaderModuleGetCompilationInfo(module.get(), callback));
  });
  const std::string scopeText = scopeError.empty() ? "" : "compiling " + std::string(label) + ": " + scopeError;

  std::vector<ShaderMessage> errors;
  for (auto& m : collected.messages) {
    if (m.kind == ShaderMessage::Kind::Error)
      errors.push_back(m);
    else if (warnings != nullptr)
      warnings->push_back(m);
  }
  if (errors.empty() && !scopeError.empty()) {
    ShaderMessage m;
    m.file = std::string(label);
    m.text = scopeText;
    errors.push_back(std::move(m));
  }
  if (!errors.empty()) {
    std::string what;
    for (const auto& m : errors) what += (what.empty() ? "" : "\n") + formatShaderMessage(m);
    throw ShaderError(what, std::move(errors));
  }
  return module;
}

}  // namespace rtwave::gpu
