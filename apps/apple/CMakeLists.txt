file(READ "${PROJECT_SOURCE_DIR}/scenarios/default.yaml" APPLE_DEFAULT_SCENARIO)
configure_file(default_scenario.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/scenarios/default.yaml")

apple_add_executable(apple
  SOURCES main.cpp cmd_run.cpp cmd_config.cpp cmd_detect.cpp cmd_eval_grasp.cpp cmd_eval_localize.cpp cmd_eval_plan.cpp cmd_eval_drive.cpp cmd_eval_dock.cpp cmd_eval_stands.cpp hall_commands.cpp cmd_hqp.cpp cmd_map.cpp cmd_lattice.cpp cmd_sim.cpp "${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp"
          $<$<BOOL:${APPLE_BUILD_BENCH}>:cmd_bench.cpp>
  DEPS apple::core apple::robot apple::perception apple::hqp apple::sim apple::skills apple::executive apple::eval apple::nav apple::plot CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
       $<$<BOOL:${APPLE_BUILD_BENCH}>:apple_bench>)
target_include_directories(apple PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(apple PRIVATE $<$<BOOL:${APPLE_BUILD_BENCH}>:APPLE_HAS_BENCH=1>)
