# The browser build: the library, compiled by clang-19 for wasm32-wasi, as one reactor module
# (rtwave.wasm) whose wgpu* imports web/js/webgpu.js implements over navigator.gpu.
#   cmake -S web -B build-web -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/wasm32-wasi.cmake && cmake --build build-web
cmake_minimum_required(VERSION 3.25)
project(rtwave_web VERSION 0.1.0 LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_SYSTEM_NAME STREQUAL "WASI")
  message(FATAL_ERROR "web/ is the browser build: configure it with -DCMAKE_TOOLCHAIN_FILE=cmake/wasm32-wasi.cmake")
endif()

include(../cmake/Sources.cmake)
include(../cmake/EmbedWgsl.cmake)
list(TRANSFORM RTWAVE_CORE_PORTABLE_SOURCES PREPEND "${RTWAVE_ROOT}/")
list(TRANSFORM RTWAVE_GPU_PORTABLE_SOURCES PREPEND "${RTWAVE_ROOT}/")
list(TRANSFORM RTWAVE_WGSL_FILES PREPEND "${RTWAVE_ROOT}/")

# Debian's header-only libraries, without the rest of /usr/include (glibc's headers are not wasm's).
set(third_party "${CMAKE_BINARY_DIR}/third_party")
file(MAKE_DIRECTORY "${third_party}")
foreach(entry tiny_gltf.h stb nlohmann)
  if(NOT EXISTS "/usr/include/${entry}")
    message(FATAL_ERROR "/usr/include/${entry} is missing: install libtinygltf-dev, libstb-dev and nlohmann-json3-dev")
  endif()
  file(CREATE_LINK "/usr/include/${entry}" "${third_party}/${entry}" SYMBOLIC)
endforeach()

add_executable(rtwave
  ${RTWAVE_CORE_PORTABLE_SOURCES}
  ${RTWAVE_GPU_PORTABLE_SOURCES}
  src/codecs_unavailable.cpp
  src/exceptions.cpp
  src/platform_web.cpp
  src/rtwave_web.cpp
  src/stb_image.cpp
  src/webgpu_layout.cpp
)
rtwave_embed_wgsl(rtwave NAMESPACE rtwave::wgsl FILES ${RTWAVE_WGSL_FILES})
set_target_properties(rtwave PROPERTIES OUTPUT_NAME rtwave SUFFIX ".wasm" RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_include_directories(rtwave PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/shim" "${RTWAVE_ROOT}/include" "${RTWAVE_ROOT}/src")
target_include_directories(rtwave SYSTEM PRIVATE "${third_party}" "${third_party}/stb")
target_compile_options(rtwave PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
# A reactor (no main; _initialize runs the constructors); wgpu* and rtwave.* are imported from
# JavaScript, so undefined symbols become imports, and the check in web/test/check_imports.mjs
# fails the tests if webgpu.js lacks any of them. The stack pointer is exported so that rtwave.js can
# restore it after a C++ throw unwinds the wasm frames.
target_link_options(rtwave PRIVATE -mexec-model=reactor -Wl,--allow-undefined -Wl,--export=__stack_pointer
                                       -Wl,--export=__indirect_function_table -Wl,--growable-table
                                       -Wl,-z,stack-size=1048576 -Wl,--initial-memory=33554432)

# The page: the wasm module beside the JavaScript and HTML that run it.
add_custom_target(rtwave_site ALL
  COMMAND "${CMAKE_COMMAND}" -E copy_directory "${CMAKE_CURRENT_SOURCE_DIR}/site" "${CMAKE_BINARY_DIR}/site"
  COMMAND "${CMAKE_COMMAND}" -E copy "$<TARGET_FILE:rtwave>" "${CMAKE_BINARY_DIR}/site/rtwave.wasm"
  DEPENDS rtwave
  COMMENT "Assembling build-web/site"
  VERBATIM)
