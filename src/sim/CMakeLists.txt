# sim: the MuJoCo world of a scenario behind the hardware interfaces.
find_package(PNG REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS EGL)

apple_add_library(sim
  SOURCES scenario.cpp warehouse.cpp mjcf.cpp world.cpp truck.cpp sensors.cpp ray_caster.cpp render.cpp image_io.cpp
  DEPS apple::core apple::interfaces apple::catalog apple::robot mujoco::mujoco
  PRIVATE_DEPS apple::nav OpenGL::EGL PNG::PNG fmt::fmt)

apple_add_test(sim_scenario_test SOURCES test/scenario_test.cpp DEPS apple::sim)
apple_add_test(sim_world_test SOURCES test/world_test.cpp DEPS apple::sim apple::robot)
apple_add_test(sim_gripper_test SOURCES test/gripper_test.cpp DEPS apple::sim)
apple_add_test(sim_sensors_test SOURCES test/sensors_test.cpp DEPS apple::sim)
apple_add_test(sim_ray_caster_test SOURCES test/ray_caster_test.cpp DEPS apple::sim apple_allocation_counter fmt::fmt)
apple_add_test(sim_driver_contract_test SOURCES test/driver_contract_test.cpp DEPS apple::sim apple::testing)
apple_add_test(sim_truck_test SOURCES test/truck_test.cpp DEPS apple::sim apple::nav)
apple_add_test(sim_warehouse_test SOURCES test/warehouse_test.cpp DEPS apple::sim apple::nav)
apple_add_test(sim_scan_points_test SOURCES test/scan_points_test.cpp DEPS apple::sim apple::nav)
# Cross-library: the palm cloud through the perception library's detector.
apple_add_test(sim_detector_cross_test SOURCES test/detector_cross_test.cpp DEPS apple::sim apple::perception)
apple_add_test(sim_fork_camera_test SOURCES test/fork_camera_test.cpp DEPS apple::sim apple::perception)
if(APPLE_BUILD_TESTS)
  # Every sim test may open the EGL context (Mesa keeps process-lifetime allocations that it never
  # frees); the suppressions name only Mesa's and GLVND's libraries. print_suppressions=0 keeps the
  # output quiet when they match.
  set_tests_properties(sim_scenario_test sim_world_test sim_gripper_test sim_sensors_test sim_ray_caster_test
                       sim_driver_contract_test sim_truck_test sim_warehouse_test sim_scan_points_test sim_detector_cross_test sim_fork_camera_test PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/test/lsan_mesa.supp:print_suppressions=0")
endif()
