# Benchmark cases, one file per benchmark, linked into `apple bench` and into apple_benchmarks.
add_library(apple_bench STATIC bench_report.cpp benchmarks.cpp kinematics_bench.cpp detect_bench.cpp hqp_bench.cpp sim_bench.cpp
                               warehouse_scene.cpp mission_bench.cpp nav_bench.cpp localize_bench.cpp plan_bench.cpp plan_bench_setup.cpp
                               smooth_bench.cpp)
target_include_directories(apple_bench PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# The lidar cases time the sim library's internal ray caster (src/sim/ray_caster.hpp) on a scene of
# their own as well as through sim::World.
target_include_directories(apple_bench PRIVATE "${PROJECT_SOURCE_DIR}/src/sim")
target_link_libraries(apple_bench
  PUBLIC benchmark::benchmark nlohmann_json::nlohmann_json
  PRIVATE apple::core apple::robot apple::robot_kdl apple::perception apple::hqp apple::control apple::sim apple::skills apple::executive apple::testing apple::nav apple::eval apple_box_world mujoco::mujoco fmt::fmt)
if(APPLE_WITH_PCL)
  # The PCL baselines of `apple bench detect` and `apple bench localize` (NDT: registration);
  # PCL reaches no other target. PCL's config looks for VTK as an optional dependency, and Debian's
  # VTK config fails without MPI: we need no VTK.
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
  find_package(PCL 1.13 REQUIRED COMPONENTS common segmentation filters kdtree search sample_consensus registration)
  target_sources(apple_bench PRIVATE detect_pcl_baseline.cpp)
  target_include_directories(apple_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(apple_bench PRIVATE ${PCL_LIBRARIES})
  target_compile_definitions(apple_bench PRIVATE APPLE_WITH_PCL=1)
  # The PCL NDT tracker of `apple bench localize` (localize_pcl_baseline.hpp, no PCL in it), on its
  # own so that its test links it and not the whole bench.
  add_library(apple_localize_pcl STATIC localize_pcl_baseline.cpp)
  target_include_directories(apple_localize_pcl PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(apple_localize_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(apple_localize_pcl PUBLIC apple::eval apple::nav PRIVATE ${PCL_LIBRARIES} fmt::fmt)
  _apple_common(apple_localize_pcl)
  # GCC 12 flags Eigen's JacobiSVD, as PCL's NDT instantiates it in this file, with a false
  # -Wmaybe-uninitialized that SYSTEM includes do not silence (it is reported at the instantiation).
  target_compile_options(apple_localize_pcl PRIVATE -Wno-maybe-uninitialized)
  target_link_libraries(apple_bench PRIVATE apple_localize_pcl)
  apple_add_test(bench_localize_pcl_baseline_test SOURCES test/localize_pcl_baseline_test.cpp DEPS apple_localize_pcl apple_box_world)
endif()
if(APPLE_WITH_OMPL)
  # OMPL's planners for `apple bench plan`, in a process of their own (plan_bench_setup.hpp says why).
  find_package(ompl 1.5 REQUIRED)
  add_executable(apple_plan_ompl plan_ompl_main.cpp plan_ompl_baseline.cpp plan_bench_setup.cpp)
  target_include_directories(apple_plan_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(apple_plan_ompl PRIVATE apple::nav apple::eval apple::sim ${OMPL_LIBRARIES} nlohmann_json::nlohmann_json fmt::fmt)
  _apple_common(apple_plan_ompl)
  target_compile_definitions(apple_plan_ompl PRIVATE APPLE_SOURCE_ROOT="${APPLE_SOURCE_ROOT}")
  target_compile_definitions(apple_bench PRIVATE APPLE_PLAN_OMPL_EXE="$<TARGET_FILE:apple_plan_ompl>")
  add_dependencies(apple_bench apple_plan_ompl)
  apple_add_test(bench_plan_ompl_baseline_test SOURCES test/plan_ompl_baseline_test.cpp plan_ompl_baseline.cpp DEPS apple::nav ${OMPL_LIBRARIES})
  target_include_directories(bench_plan_ompl_baseline_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(bench_plan_ompl_baseline_test SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
endif()
# The peers of `apple bench hqp` (hqp_peers.hpp), from sources the user provides: a folder holding
# qpmad/ (github.com/asherikov/qpmad, with its generated include/qpmad/config.h) and lexls/
# (github.com/jrl-umi3218/lexls), both header-only on Eigen. Nothing is downloaded; docs/hqp.md.
set(APPLE_HQP_PEERS_DIR "" CACHE PATH "Folder with qpmad/ and lexls/ sources for apple bench hqp (optional)")
if(APPLE_HQP_PEERS_DIR)
  foreach(header qpmad/include/qpmad/config.h lexls/include/lexls/lexlsi.h)
    if(NOT EXISTS "${APPLE_HQP_PEERS_DIR}/${header}")
      message(FATAL_ERROR "APPLE_HQP_PEERS_DIR=${APPLE_HQP_PEERS_DIR} has no ${header} (docs/hqp.md, \"Benchmark\")")
    endif()
  endforeach()
  target_sources(apple_bench PRIVATE hqp_peers.cpp)
  target_include_directories(apple_bench SYSTEM PRIVATE "${APPLE_HQP_PEERS_DIR}/qpmad/include" "${APPLE_HQP_PEERS_DIR}/lexls/include")
  target_compile_definitions(apple_bench PRIVATE APPLE_WITH_HQP_PEERS=1)
endif()
target_compile_definitions(apple_bench PRIVATE APPLE_SOURCE_ROOT="${APPLE_SOURCE_ROOT}")
_apple_common(apple_bench)

apple_add_executable(apple_benchmarks SOURCES apple_benchmarks_main.cpp DEPS apple_bench)
