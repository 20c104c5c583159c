# One folder per example: its WGSL program and a small C++ driver. The same programs are built into
# the rtwave tool by name (src/programs/builtin_programs.cpp).
foreach(example triangle stress sponza pathtracer)
  add_executable(example_${example} ${example}/main.cpp)
  set_target_properties(example_${example} PROPERTIES OUTPUT_NAME ${example})
  target_compile_definitions(example_${example} PRIVATE EXAMPLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/${example}")
  target_include_directories(example_${example} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(example_${example} PRIVATE rtwave rtwave_warnings)
endforeach()
