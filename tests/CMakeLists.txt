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
target_link_libraries(rtwave_gpu_tests PRIVATE rtwave GTest::gtest GTest::gtest_main rtwave_warnings)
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

# Scenes, acceleration structures and the CPU reference: no GPU needed.
add_executable(rtwave_scene_tests
  scene/loader_test.cpp
  scene/procedural_test.cpp
  scene/hostile_input_test.cpp
  accel/bvh_test.cpp
  cpu/reference_test.cpp
)
target_include_directories(rtwave_scene_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rtwave_scene_tests PRIVATE rtwave GTest::gtest GTest::gtest_main rtwave_warnings)
gtest_discover_tests(rtwave_scene_tests DISCOVERY_TIMEOUT 60)

# The wavefront pipeline and its GPU structures, against the CPU reference (lavapipe).
add_executable(rtwave_trace_tests
  trace/tlas_gpu_test.cpp
  trace/trace_gpu_test.cpp
  trace/pipeline_test.cpp
  trace/gpu_scene_test.cpp
)
rtwave_embed_wgsl(rtwave_trace_tests NAMESPACE rtwave::test_wgsl FILES
  trace/kernels/trace_rays.wgsl
)
target_include_directories(rtwave_trace_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rtwave_trace_tests PRIVATE rtwave GTest::gtest GTest::gtest_main rtwave_warnings)
gtest_discover_tests(rtwave_trace_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

# The command-line tool, run as a process.
add_executable(rtwave_cli_tests cli/cli_test.cpp)
target_compile_definitions(rtwave_cli_tests PRIVATE RTWAVE_CLI="$<TARGET_FILE:rtwave_cli>")
target_link_libraries(rtwave_cli_tests PRIVATE rtwave GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json PkgConfig::STB rtwave_warnings)
add_dependencies(rtwave_cli_tests rtwave_cli)
gtest_discover_tests(rtwave_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")

# The examples, run as a user runs them.
add_test(NAME examples.triangle COMMAND example_triangle triangle ${CMAKE_CURRENT_BINARY_DIR}/example_triangle.png)
add_test(NAME examples.stress COMMAND example_stress 3 4)
add_test(NAME examples.sponza_box COMMAND example_sponza /usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf 1
         ${CMAKE_CURRENT_BINARY_DIR}/example_sponza.png)
set_tests_properties(examples.triangle examples.stress examples.sponza_box PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp")
