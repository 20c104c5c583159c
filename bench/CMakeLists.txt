# Benchmarks: programs that print Markdown tables of medians, spreads and ratios against a baseline
# measured in the same run. Speed targets live here, never in tests.
add_executable(rtwave_cpu_bench cpu_bench.cpp)
set_target_properties(rtwave_cpu_bench PROPERTIES OUTPUT_NAME rtwave-cpu-bench)
target_link_libraries(rtwave_cpu_bench PRIVATE rtwave rtwave_internal rtwave_warnings)

find_package(embree 3 REQUIRED)
add_executable(rtwave_bench rtwave_bench.cpp embree_tracer.cpp convergence.cpp)
target_compile_definitions(rtwave_bench PRIVATE RTWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # examples/assets
set_target_properties(rtwave_bench PROPERTIES OUTPUT_NAME rtwave-bench)
target_link_libraries(rtwave_bench PRIVATE rtwave rtwave_internal embree nlohmann_json::nlohmann_json rtwave_warnings)
