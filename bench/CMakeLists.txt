# Benchmark cases, one file per benchmark, linked into `apple bench` and into apple_benchmarks.
add_library(apple_bench STATIC bench_report.cpp benchmarks.cpp kinematics_bench.cpp)
target_include_directories(apple_bench PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(apple_bench
  PUBLIC benchmark::benchmark nlohmann_json::nlohmann_json
  PRIVATE apple::robot apple::robot_kdl fmt::fmt)
target_compile_definitions(apple_bench PRIVATE APPLE_SOURCE_ROOT="${APPLE_SOURCE_ROOT}")
_apple_common(apple_bench)

apple_add_executable(apple_benchmarks SOURCES apple_benchmarks_main.cpp DEPS apple_bench)
