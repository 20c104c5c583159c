find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per module; every TEST becomes its own CTest entry through gtest_discover_tests.
add_executable(rtwave_gpu_tests
  gpu/device_test.cpp
  gpu/roundtrip_test.cpp
  gpu/indirect_test.cpp
  gpu/timestamp_test.cpp
  gpu/shader_test.cpp
)
rtwave_embed_wgsl(rtwave_gpu_tests NAMESPACE rtwave::test_wgsl FILES
  gpu/kernels/scale_u32.wgsl
  gpu/kernels/emit_prep_consume.wgsl
  gpu/kernels/busy_loop.wgsl
)
target_link_libraries(rtwave_gpu_tests PRIVATE rtwave rtwave_internal GTest::gtest GTest::gtest_main rtwave_warnings)
# Tests pick the CPU adapter unless RTWAVE_ADAPTER says otherwise, so CI and every machine test lavapipe.
gtest_discover_tests(rtwave_gpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

add_test(NAME cli.info_names_the_adapter COMMAND rtwave_cli info --adapter cpu)
set_tests_properties(cli.info_names_the_adapter PROPERTIES PASS_REGULAR_EXPRESSION "type: +CPU"
                     ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")
add_test(NAME cli.bad_option_exits_2
         COMMAND sh -c "\"$0\" info --no-such-option; test $? -eq 2" $<TARGET_FILE:rtwave_cli>)
add_test(NAME cli.missing_vulkan_driver_names_the_package COMMAND rtwave_cli info)
set_tests_properties(cli.missing_vulkan_driver_names_the_package PROPERTIES
                     ENVIRONMENT "VK_DRIVER_FILES=/nonexistent/vulkan_icd.json;XDG_RUNTIME_DIR=/tmp"
                     PASS_REGULAR_EXPRESSION "no Vulkan driver is installed: install mesa-vulkan-drivers")

# Every example answers --help with its usage (exit 0) and refuses what it does not take (exit 2),
# before touching the GPU or any file.
foreach(example triangle stress sponza pathtracer)
  add_test(NAME examples.${example}_help COMMAND example_${example} --help)
  set_tests_properties(examples.${example}_help PROPERTIES PASS_REGULAR_EXPRESSION "^usage: ${example} ")
  add_test(NAME examples.${example}_refuses_unknown_options
           COMMAND sh -c "\"$0\" --no-such-option 2>&1 | grep -q 'unknown option --no-such-option'; test $? -eq 0 && \"$0\" --no-such-option 2>/dev/null; test $? -eq 2"
                   $<TARGET_FILE:example_${example}>)
endforeach()
add_test(NAME examples.triangle_refuses_an_output_it_cannot_write
         COMMAND sh -c "cd \"$1\" && \"$0\" triangle out.jpg 2>&1 | grep -q 'must end in .png' && test ! -e out.jpg"
                 $<TARGET_FILE:example_triangle> ${CMAKE_CURRENT_BINARY_DIR})

# Scenes, acceleration structures and the CPU reference: no GPU needed.
add_executable(rtwave_scene_tests
  scene/loader_test.cpp
  scene/animation_test.cpp
  scene/procedural_test.cpp
  scene/hostile_input_test.cpp
  scene/gltf_formats_test.cpp
  scene/gltf_materials_test.cpp
  scene/image_decode_test.cpp
  scene/draco_test.cpp
  accel/bvh_test.cpp
  accel/light_tree_test.cpp
  cpu/reference_test.cpp
)
target_include_directories(rtwave_scene_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rtwave_scene_tests PRIVATE RTWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(rtwave_scene_tests PRIVATE rtwave rtwave_internal GTest::gtest GTest::gtest_main meshoptimizer::meshoptimizer
                      draco::draco PkgConfig::STB PkgConfig::WEBP rtwave_warnings)
gtest_discover_tests(rtwave_scene_tests DISCOVERY_TIMEOUT 60)

# The wavefront pipeline and its GPU structures, against the CPU reference (lavapipe).
add_executable(rtwave_trace_tests
  trace/tlas_gpu_test.cpp
  trace/trace_gpu_test.cpp
  trace/pipeline_test.cpp
  trace/gpu_scene_test.cpp
  trace/scene_footprint_test.cpp
  trace/deform_gpu_test.cpp
  trace/program_checks_test.cpp
)
rtwave_embed_wgsl(rtwave_trace_tests NAMESPACE rtwave::test_wgsl FILES
  trace/kernels/trace_rays.wgsl
)
target_include_directories(rtwave_trace_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rtwave_trace_tests PRIVATE RTWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(rtwave_trace_tests PRIVATE rtwave rtwave_internal GTest::gtest GTest::gtest_main rtwave_warnings)
gtest_discover_tests(rtwave_trace_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

# Rendering: the pathtracer program against closed-form answers (lavapipe).
add_executable(rtwave_render_tests render/pathtracer_test.cpp render/materials_test.cpp render/albedo_tables_test.cpp
                                   render/microfacet_gpu_test.cpp render/pixel_sums_test.cpp
                                   render/sampler_test.cpp render/aov_test.cpp
                                   render/denoiser_test.cpp render/light_selection_test.cpp render/temporal_test.cpp)
rtwave_embed_wgsl(rtwave_render_tests NAMESPACE rtwave::test_wgsl FILES
  render/kernels/microfacet_eval.wgsl
  render/kernels/sample_values.wgsl
  render/kernels/light_choices.wgsl
)
target_include_directories(rtwave_render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rtwave_render_tests PRIVATE rtwave rtwave_internal GTest::gtest GTest::gtest_main PkgConfig::STB rtwave_warnings)
gtest_discover_tests(rtwave_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

# The command-line tool, run as a process.
add_executable(rtwave_cli_tests cli/cli_test.cpp cli/user_program_test.cpp cli/scene_files_test.cpp cli/options_test.cpp
                                 cli/shard_test.cpp)
target_compile_definitions(rtwave_cli_tests PRIVATE RTWAVE_CLI="$<TARGET_FILE:rtwave_cli>" RTWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(rtwave_cli_tests PRIVATE rtwave rtwave_internal GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json PkgConfig::STB
                      OpenEXR::OpenEXR rtwave_warnings)
target_include_directories(rtwave_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rtwave_cli_tests PRIVATE meshoptimizer::meshoptimizer)
add_dependencies(rtwave_cli_tests rtwave_cli)
gtest_discover_tests(rtwave_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

# The examples, run as a user runs them.
add_test(NAME examples.triangle COMMAND example_triangle triangle ${CMAKE_CURRENT_BINARY_DIR}/example_triangle.png)
add_test(NAME examples.stress COMMAND example_stress 3 4)
add_test(NAME examples.sponza_box COMMAND example_sponza /usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf 1
         ${CMAKE_CURRENT_BINARY_DIR}/example_sponza.png)
set_tests_properties(examples.triangle examples.stress examples.sponza_box PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

# ---- fuzzing: the harnesses of fuzz/, built with clang in a second tree, each run for 30 s ----
set(RTWAVE_GLTF_MODELS /usr/share/assimp/models/glTF2)
set(RTWAVE_OBJ_MODELS /usr/share/assimp/models/OBJ)
if(RTWAVE_FUZZ_SMOKE)
  find_program(RTWAVE_CLANGXX NAMES clang++-14 clang++)
  if(RTWAVE_CLANGXX)
    include(ExternalProject)
    ExternalProject_Add(rtwave_fuzzers
      SOURCE_DIR "${CMAKE_SOURCE_DIR}"
      BINARY_DIR "${CMAKE_BINARY_DIR}/fuzz"
      CMAKE_ARGS -DCMAKE_CXX_COMPILER=${RTWAVE_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRTWAVE_CORE_ONLY=ON
                 -DRTWAVE_FUZZ=ON -DRTWAVE_SANITIZE=address,undefined
      BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target fuzz_gltf fuzz_obj fuzz_image fuzz_wgsl
      INSTALL_COMMAND ""
      BUILD_ALWAYS ON
      USES_TERMINAL_BUILD ON)
    set(smoke "${CMAKE_SOURCE_DIR}/fuzz/run_smoke.sh")
    set(fuzz_bin "${CMAKE_BINARY_DIR}/fuzz/fuzz")
    set(artifacts "${CMAKE_BINARY_DIR}/fuzz-artifacts")
    add_test(NAME fuzz.gltf COMMAND ${smoke} ${fuzz_bin}/fuzz_gltf 8 ${artifacts}
             ${RTWAVE_GLTF_MODELS}/BoxTextured-glTF-Embedded/BoxTextured.gltf
             ${RTWAVE_GLTF_MODELS}/simple_skin/simple_skin.gltf
             ${RTWAVE_GLTF_MODELS}/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf
             ${CMAKE_CURRENT_SOURCE_DIR}/data/khronos/SimpleMorph.gltf
             ${RTWAVE_GLTF_MODELS}/RecursiveNodes/RecursiveNodes.gltf
             ${RTWAVE_GLTF_MODELS}/IndexOutOfRange/IndexOutOfRange.gltf
             ${CMAKE_CURRENT_SOURCE_DIR}/scene/regressions/dag_2pow40.gltf
             ${CMAKE_SOURCE_DIR}/fuzz/seeds/draco_grid.gltf ${CMAKE_SOURCE_DIR}/fuzz/seeds/meshopt_grid.gltf
             ${CMAKE_SOURCE_DIR}/fuzz/seeds/draco_wide_attributes.gltf ${CMAKE_SOURCE_DIR}/fuzz/seeds/texture_bomb.gltf)
    add_test(NAME fuzz.glb COMMAND ${smoke} ${fuzz_bin}/fuzz_gltf 6 ${artifacts}
             ${RTWAVE_GLTF_MODELS}/BoxTextured-glTF-Binary/BoxTextured.glb
             ${RTWAVE_GLTF_MODELS}/BoxBadNormals-glTF-Binary/BoxBadNormals.glb
             ${RTWAVE_GLTF_MODELS}/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb)
    add_test(NAME fuzz.obj COMMAND ${smoke} ${fuzz_bin}/fuzz_obj 6 ${artifacts}
             ${RTWAVE_OBJ_MODELS}/box.obj ${RTWAVE_OBJ_MODELS}/number_formats.obj
             ${RTWAVE_OBJ_MODELS}/concave_polygon.obj ${RTWAVE_OBJ_MODELS}/cube_usemtl.obj
             ${RTWAVE_OBJ_MODELS}/testmixed.obj)
    add_test(NAME fuzz.image COMMAND ${smoke} ${fuzz_bin}/fuzz_image 6 ${artifacts}
             ${CMAKE_SOURCE_DIR}/fuzz/seeds/png_bomb_16384.png ${CMAKE_SOURCE_DIR}/fuzz/seeds/hdr_bomb_13000.hdr
             ${CMAKE_SOURCE_DIR}/fuzz/seeds/hdr_zero_run.hdr ${CMAKE_SOURCE_DIR}/fuzz/seeds/hdr_small.hdr
             ${CMAKE_SOURCE_DIR}/fuzz/seeds/tga_declares_2056x16136.tga
             ${RTWAVE_GLTF_MODELS}/BoxTextured-glTF/CesiumLogoFlat.png)
    add_test(NAME fuzz.wgsl COMMAND ${smoke} ${fuzz_bin}/fuzz_wgsl 6 ${artifacts}
             ${CMAKE_SOURCE_DIR}/examples/triangle/triangle.wgsl ${CMAKE_SOURCE_DIR}/examples/stress/stress.wgsl
             ${CMAKE_SOURCE_DIR}/examples/sponza/sponza.wgsl ${CMAKE_SOURCE_DIR}/examples/pathtracer/pathtracer.wgsl)
    set_tests_properties(fuzz.gltf fuzz.glb fuzz.obj fuzz.image fuzz.wgsl PROPERTIES LABELS fuzz TIMEOUT 120)
  else()
    # Never a silent pass: without clang the fuzz smoke runs fail, saying what to install.
    add_test(NAME fuzz.clang_is_installed COMMAND sh -c "echo 'clang++ not found: install clang (setup.sh does)'; exit 1")
  endif()
endif()

# Inputs that once crashed or hung a loader (fuzzing finds, hostile files): each must load or fail cleanly.
target_compile_definitions(rtwave_scene_tests PRIVATE RTWAVE_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/scene/regressions")

# The installed package, used from outside the tree (find_package(rtwave) and pkg-config). Not in
# sanitizer builds: their libraries need the sanitizer runtime the consumer does not link.
if(NOT RTWAVE_SANITIZE)
  add_test(NAME install.out_of_tree_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(install.out_of_tree_consumer PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "consumer: ok.*consumer: ok.*wrote .*cli.png")
endif()

# webgpu.js's handling of the module's pointers, in Node (no browser): unsigned past 2 GiB.
add_test(NAME web.pointers_are_unsigned COMMAND node ${PROJECT_SOURCE_DIR}/web/test/unsigned_pointers.mjs)

# The browser build (build-web/site, which setup.sh makes) in headless Chromium and Firefox: scenes
# against the native CPU render, and the native error messages (web/test/run.mjs).
set(RTWAVE_WEB_SITE "${PROJECT_SOURCE_DIR}/build-web/site" CACHE PATH "The browser build's site (cmake -S web -B build-web)")
foreach(browser chromium firefox)
  add_test(NAME browser.${browser}
           COMMAND node ${PROJECT_SOURCE_DIR}/web/test/run.mjs --site ${RTWAVE_WEB_SITE} --native $<TARGET_FILE:rtwave_cli> --browser ${browser})
  set_tests_properties(browser.${browser} PROPERTIES LABELS browser TIMEOUT 900)
endforeach()

# A one-node Slurm from Debian's packages runs a job array of renders and a merge (SPEC §12); skipped
# (exit 77, with the reason) where it cannot run.
add_test(NAME cluster.slurm_job_arrays_render_and_merge_bit_for_bit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_test.sh $<TARGET_FILE:rtwave_cli>)
set_tests_properties(cluster.slurm_job_arrays_render_and_merge_bit_for_bit PROPERTIES
                     LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 600 ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")
