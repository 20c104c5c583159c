# libFuzzer harnesses for the scene loaders and the CPU acceleration-structure builds. Built with
# clang (-fsanitize=fuzzer plus RTWAVE_SANITIZE) when RTWAVE_FUZZ is ON; README says how to run them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "RTWAVE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

foreach(format gltf obj)
  add_executable(fuzz_${format} fuzz_scene.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE RTWAVE_FUZZ_FORMAT=$<IF:$<STREQUAL:${format},gltf>,1,2>)
  target_compile_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${format} PRIVATE rtwave_core rtwave_internal rtwave_warnings)
endforeach()

# Image bytes through the decoder (textures and environment maps).
add_executable(fuzz_image fuzz_image.cpp)
# The user-program checks: no WebGPU needed, only rtwave's own WGSL parts to check names against.
add_executable(fuzz_wgsl fuzz_wgsl.cpp ${RTWAVE_ROOT}/src/trace/program_checks.cpp ${RTWAVE_ROOT}/src/trace/wgsl_tokens.cpp
                         ${RTWAVE_ROOT}/src/gpu/shader_message.cpp)
rtwave_embed_wgsl(fuzz_wgsl NAMESPACE rtwave::wgsl FILES ${RTWAVE_ROOT}/src/trace/rt_scene.wgsl ${RTWAVE_ROOT}/src/trace/rt_materials.wgsl
                  ${RTWAVE_ROOT}/src/trace/rt_stages.wgsl ${RTWAVE_ROOT}/src/trace/rt_lights.wgsl ${RTWAVE_ROOT}/src/trace/wavefront.wgsl)
foreach(harness fuzz_image fuzz_wgsl)
  target_compile_options(${harness} PRIVATE -fsanitize=fuzzer)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${harness} PRIVATE rtwave_core rtwave_internal rtwave_warnings)
endforeach()
