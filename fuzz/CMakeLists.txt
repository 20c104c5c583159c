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
