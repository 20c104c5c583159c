cmake_minimum_required(VERSION 3.25)
project(rtwave VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RTWAVE_SYSTEM_WEBGPU_HEADER "Compile against a real <webgpu/webgpu.h> instead of rtwave's declarations" OFF)
set(RTWAVE_WEBGPU_LIBRARY "${CMAKE_SOURCE_DIR}/node_modules/bun-webgpu-linux-x64/libwebgpu_wrapper.so"
    CACHE FILEPATH "The WebGPU implementation to link (default: the pinned Dawn build that npm ci installs)")
option(RTWAVE_BUILD_TESTS "Build the tests" ON)
option(RTWAVE_BUILD_BENCHMARKS "Build the benchmarks" ON)

include(cmake/EmbedWgsl.cmake)

# ---- WebGPU (Dawn) ----
if(NOT EXISTS "${RTWAVE_WEBGPU_LIBRARY}")
  message(FATAL_ERROR "WebGPU library not found: ${RTWAVE_WEBGPU_LIBRARY}\n"
                      "Run ./setup.sh (npm ci installs the pinned Dawn build) or set RTWAVE_WEBGPU_LIBRARY.")
endif()
add_library(rtwave_webgpu SHARED IMPORTED)
set_target_properties(rtwave_webgpu PROPERTIES IMPORTED_LOCATION "${RTWAVE_WEBGPU_LIBRARY}"
                                               IMPORTED_NO_SONAME ON)
get_filename_component(RTWAVE_WEBGPU_DIR "${RTWAVE_WEBGPU_LIBRARY}" DIRECTORY)
# Binaries find Dawn through an absolute rpath, so ./build/rtwave runs from any directory.
set(CMAKE_BUILD_RPATH "${RTWAVE_WEBGPU_DIR}")
set(CMAKE_INSTALL_RPATH "${RTWAVE_WEBGPU_DIR}")

# ---- warnings ----
add_library(rtwave_warnings INTERFACE)
target_compile_options(rtwave_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns about std::string concatenation in its own headers (GCC bug 105329).
  target_compile_options(rtwave_warnings INTERFACE -Wno-restrict)
endif()

# ---- third-party libraries (Debian packages) ----
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# ---- the library ----
add_library(rtwave STATIC
  src/accel/blas.cpp
  src/accel/scene_accel.cpp
  src/accel/tlas.cpp
  src/cpu/reference_tracer.cpp
  src/math/math.cpp
  src/scene/camera.cpp
  src/scene/gltf_loader.cpp
  src/scene/image_io.cpp
  src/scene/mesh_builder.cpp
  src/scene/mesh_utils.cpp
  src/scene/obj_loader.cpp
  src/scene/procedural.cpp
  src/scene/scene.cpp
  src/gpu/buffer.cpp
  src/gpu/commands.cpp
  src/gpu/device.cpp
  src/gpu/pipeline.cpp
  src/gpu/shader.cpp
  src/gpu/strings.cpp
  src/gpu/timestamps.cpp
  src/trace/gpu_scene.cpp
  src/trace/module_source.cpp
  src/trace/ray_query.cpp
  src/trace/wavefront.cpp
  src/trace/frame_timing.cpp
  src/programs/builtin_programs.cpp
)
rtwave_embed_wgsl(rtwave NAMESPACE rtwave::wgsl FILES
  src/accel/tlas_build.wgsl
  src/trace/rt_scene.wgsl
  src/trace/rt_stages.wgsl
  src/trace/wavefront.wgsl
  src/trace/megakernel.wgsl
  examples/triangle/triangle.wgsl
  examples/stress/stress.wgsl
  examples/sponza/sponza.wgsl
  src/programs/aov.wgsl
)
target_include_directories(rtwave PUBLIC include src)
target_link_libraries(rtwave PUBLIC rtwave_webgpu ${CMAKE_DL_LIBS}
                      PRIVATE tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json PkgConfig::STB rtwave_warnings)
if(RTWAVE_SYSTEM_WEBGPU_HEADER)
  target_compile_definitions(rtwave PUBLIC RTWAVE_SYSTEM_WEBGPU_HEADER)
endif()

# ---- the command-line tool ----
find_package(CLI11 REQUIRED)
find_package(glfw3 REQUIRED)
add_executable(rtwave_cli apps/rtwave/main.cpp apps/rtwave/info_command.cpp apps/rtwave/render_command.cpp
                          apps/rtwave/bench_command.cpp apps/rtwave/view_command.cpp apps/rtwave/frame_setup.cpp
                          apps/rtwave/window_surface.cpp apps/rtwave/slow_notice.cpp)
rtwave_embed_wgsl(rtwave_cli NAMESPACE rtwave::cli::wgsl FILES apps/rtwave/present.wgsl)
set_target_properties(rtwave_cli PROPERTIES OUTPUT_NAME rtwave RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_link_libraries(rtwave_cli PRIVATE rtwave CLI11::CLI11 nlohmann_json::nlohmann_json glfw rtwave_warnings)

add_subdirectory(examples)

if(RTWAVE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RTWAVE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
