// C++ throws in the browser build. The wasm32 libc++abi has no unwinder, so a throw hands the
// exception's what() to JavaScript (rtwave.js), which unwinds the wasm frames by throwing a JS error
// to the caller of the exported function and restores the stack pointer. Catch clauses are compiled
// out (-fignore-exceptions): every error ends the exported call that raised it, with its message.
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

extern "C" {

[[noreturn]] __attribute__((import_module("rtwave"), import_name("throw_error"))) void rtwaveThrowToJavaScript(
    const char* message, size_t length);

void* __cxa_allocate_exception(size_t size) noexcept { return std::malloc(size); }
void __cxa_free_exception(void* object) noexcept { std::free(object); }

// On WebAssembly, C++ destructors return `this` (as on 32-bit ARM): the destructor's type says so, or
// the indirect call traps on a signature mismatch.
[[noreturn]] void __cxa_throw(void* object, std::type_info*, void* (*destroy)(void*)) {
  static std::string message;  // outlives the unwound frames, until the next throw
  // Everything rtwave, the JSON parser and libc++ throw derives from std::exception alone, so the
  // object starts with its std::exception part.
  message = static_cast<const std::exception*>(object)->what();
  if (destroy != nullptr) destroy(object);
  std::free(object);
  rtwaveThrowToJavaScript(message.data(), message.size());
}

}  // extern "C"
