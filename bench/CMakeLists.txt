# Benchmark cases, one file per benchmark, linked into `apple bench` and into apple_benchmarks.
add_library(apple_bench STATIC bench_report.cpp benchmarks.cpp kinematics_bench.cpp detect_bench.cpp hqp_bench.cpp sim_bench.cpp mission_bench.cpp)
target_include_directories(apple_bench PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(apple_bench
  PUBLIC benchmark::benchmark nlohmann_json::nlohmann_json
  PRIVATE apple::core apple::robot apple::robot_kdl apple::perception apple::hqp apple::control apple::sim apple::skills apple::executive apple::testing mujoco::mujoco fmt::fmt)
if(APPLE_WITH_PCL)
  # The PCL baseline of `apple bench detect`; PCL reaches no other target. PCL's config looks for
  # VTK as an optional dependency, and Debian's VTK config fails without MPI: we need no VTK.
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
  find_package(PCL 1.13 REQUIRED COMPONENTS common segmentation filters kdtree search sample_consensus)
  target_sources(apple_bench PRIVATE detect_pcl_baseline.cpp)
  target_include_directories(apple_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(apple_bench PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(apple_bench PRIVATE APPLE_WITH_PCL=1)
endif()
target_compile_definitions(apple_bench PRIVATE APPLE_SOURCE_ROOT="${APPLE_SOURCE_ROOT}")
_apple_common(apple_bench)

apple_add_executable(apple_benchmarks SOURCES apple_benchmarks_main.cpp DEPS apple_bench)
