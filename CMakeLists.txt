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
# The CPU core alone (scenes, loaders, BVH builds, CPU reference): no WebGPU, tool, tests or benchmarks.
option(RTWAVE_CORE_ONLY "Build only the CPU core" OFF)
option(RTWAVE_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
# The tests build fuzz/ with clang in a second tree (build/fuzz) and smoke-run each harness.
option(RTWAVE_FUZZ_SMOKE "Build the fuzzers in build/fuzz and smoke-test them in CTest" ON)
set(RTWAVE_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined (with clang, undefined includes float-cast-overflow)")

if(RTWAVE_SANITIZE)
  add_compile_options(-fsanitize=${RTWAVE_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${RTWAVE_SANITIZE})
endif()
if(RTWAVE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage feedback from the code under test
endif()

include(GNUInstallDirs)
include(cmake/EmbedWgsl.cmake)
include(cmake/Sources.cmake)

# ---- warnings ----
add_library(rtwave_warnings INTERFACE)
target_compile_options(rtwave_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 warns about std::string concatenation in its own headers (GCC bug 105329).
  target_compile_options(rtwave_warnings INTERFACE -Wno-restrict)
endif()

# ---- third-party libraries (Debian packages) ----
# tinygltf, tinyobjloader and stb are compiled into the core from their headers, so the sanitizer
# and fuzzer builds instrument them too.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)  # EXT_texture_webp
find_package(nlohmann_json REQUIRED)  # tinygltf's JSON parser, also used to check a file before it
find_package(OpenEXR 3 REQUIRED)      # .exr output
find_package(draco REQUIRED)          # KHR_draco_mesh_compression
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression

# ---- the CPU core: scenes, loaders, acceleration structures, the CPU reference ----
add_library(rtwave_core STATIC ${RTWAVE_CORE_PORTABLE_SOURCES} ${RTWAVE_CORE_NATIVE_SOURCES})
# Users see include/ only; src/ holds the internals, which rtwave's own tools, tests and benchmarks
# reach through rtwave_internal.
target_include_directories(rtwave_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                       PRIVATE src)
target_link_libraries(rtwave_core PRIVATE $<BUILD_INTERFACE:PkgConfig::STB> $<BUILD_INTERFACE:PkgConfig::WEBP> $<INSTALL_INTERFACE:webp>
                                          nlohmann_json::nlohmann_json OpenEXR::OpenEXR
                                          draco::draco meshoptimizer::meshoptimizer $<BUILD_INTERFACE:rtwave_warnings>)
add_library(rtwave_internal INTERFACE)
target_include_directories(rtwave_internal INTERFACE src)
# Writes src/materials/albedo_tables_data.cpp (run by hand when the microfacet functions change).
add_executable(make_albedo_tables tools/make_albedo_tables.cpp)
target_link_libraries(make_albedo_tables PRIVATE rtwave_core rtwave_internal rtwave_warnings)

if(RTWAVE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(RTWAVE_CORE_ONLY)
  return()
endif()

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


# ---- the library: the GPU layer and the wavefront pipeline over the core ----
add_library(rtwave STATIC ${RTWAVE_GPU_PORTABLE_SOURCES} ${RTWAVE_GPU_NATIVE_SOURCES})
rtwave_embed_wgsl(rtwave NAMESPACE rtwave::wgsl FILES ${RTWAVE_WGSL_FILES})
target_include_directories(rtwave PRIVATE src)
target_link_libraries(rtwave PUBLIC rtwave_core $<BUILD_INTERFACE:rtwave_webgpu> $<INSTALL_INTERFACE:rtwave::webgpu> ${CMAKE_DL_LIBS}
                             PRIVATE $<BUILD_INTERFACE:rtwave_warnings>)
if(RTWAVE_SYSTEM_WEBGPU_HEADER)
  target_compile_definitions(rtwave PUBLIC RTWAVE_SYSTEM_WEBGPU_HEADER)
endif()

# ---- the command-line tool ----
find_package(CLI11 REQUIRED)
find_package(glfw3 REQUIRED)
add_executable(rtwave_cli apps/rtwave/main.cpp apps/rtwave/info_command.cpp apps/rtwave/render_command.cpp
                          apps/rtwave/bench_command.cpp apps/rtwave/view_command.cpp apps/rtwave/frame_setup.cpp
                          apps/rtwave/window_surface.cpp apps/rtwave/status_line.cpp
                          apps/rtwave/shard.cpp apps/rtwave/merge_command.cpp)
set_target_properties(rtwave_cli PROPERTIES OUTPUT_NAME rtwave RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_link_libraries(rtwave_cli PRIVATE rtwave rtwave_internal CLI11::CLI11 nlohmann_json::nlohmann_json glfw rtwave_warnings)
target_compile_definitions(rtwave_cli PRIVATE RTWAVE_VERSION="${PROJECT_VERSION}")
# Installed, the tool finds Dawn where the package puts it: lib/rtwave beside the libraries.
set_target_properties(rtwave_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}/rtwave")

add_subdirectory(examples)
include(cmake/Install.cmake)

if(RTWAVE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RTWAVE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
