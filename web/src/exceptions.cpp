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

__attribute__((import_module("rtwave"), import_name("throw_error"))) [[noreturn]] void rtwaveThrowToJavaScript(
    const char* message, size_t length);

// libc++abi's, given the object's own type as its static type: an upcast to std::exception.
void* __dynamic_cast(const void* object, const std::type_info* objectType, const std::type_info* target,
                     std::ptrdiff_t hint);

void* __cxa_allocate_exception(size_t size) noexcept { return std::malloc(size); }
void __cxa_free_exception(void* object) noexcept { std::free(object); }

[[noreturn]] void __cxa_throw(void* object, std::type_info* type, void (*destroy)(void*)) {
  static std::string message;  // outlives the unwound frames, until the next throw
  const auto* e = static_cast<const std::exception*>(__dynamic_cast(object, type, &typeid(std::exception), -1));
  message = e != nullptr ? e->what() : std::string("an exception of type ") + type->name();
  if (destroy != nullptr) destroy(object);
  std::free(object);
  rtwaveThrowToJavaScript(message.data(), message.size());
}

}  // extern "C"
