#include "scene/gltf_compression.h"

#include <tiny_gltf.h>

namespace rtwave {

namespace {
// A pointer, not a string: thread_local objects with destructors need __cxa_thread_atexit, which the
// browser build's C++ library lacks.
thread_local const DecodeContext* gDecodeContext = nullptr;
}  // namespace

DecodeError::DecodeError(const std::string& what) : SceneError((gDecodeContext != nullptr ? gDecodeContext->prefix() : "") + what) {}

DecodeContext::DecodeContext(std::string prefix) : prefix_(std::move(prefix)), previous_(gDecodeContext) { gDecodeContext = this; }
DecodeContext::~DecodeContext() { gDecodeContext = previous_; }


const nlohmann::json* meshoptExtension(const nlohmann::json& object) {
  if (!object.is_object() || !object.contains("extensions") || !object["extensions"].is_object()) return nullptr;
  for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
    if (object["extensions"].contains(name) && object["extensions"][name].is_object()) return &object["extensions"][name];
  return nullptr;
}

const tinygltf::Value* meshoptExtension(const tinygltf::ExtensionMap& extensions) {
  for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
    if (auto it = extensions.find(name); it != extensions.end() && it->second.IsObject()) return &it->second;
  return nullptr;
}


bool prepareCompressedJson(nlohmann::json& doc) {
  if (!doc.is_object()) return false;
  bool changed = false;
  if (doc.contains("buffers") && doc["buffers"].is_array())
    for (nlohmann::json& buffer : doc["buffers"]) {
      if (meshoptExtension(buffer) == nullptr || buffer.contains("uri")) continue;
      buffer["uri"] = "data:application/octet-stream;base64,AAAAAA==";  // tinygltf refuses an empty one
      buffer["byteLength"] = 4;
      changed = true;
    }
  if (doc.contains("meshes") && doc["meshes"].is_array())
    for (nlohmann::json& mesh : doc["meshes"]) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (nlohmann::json& prim : mesh["primitives"]) {
        if (!prim.is_object() || !prim.contains("indices") || !prim.contains("extensions") || !prim["extensions"].is_object() ||
            !prim["extensions"].contains("KHR_draco_mesh_compression"))
          continue;
        prim.erase("indices");
        changed = true;
      }
    }
  return changed;
}

}  // namespace rtwave
