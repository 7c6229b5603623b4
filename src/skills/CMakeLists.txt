# skills: what the robot can do as pure tick functions (pick and place), their recipes and planning.
apple_add_library(skills
  SOURCES targets.cpp pick_recipes.cpp cycle_planner.cpp pick_place.cpp reach_map.cpp stands.cpp
          drive_planner.cpp line_drive.cpp drive_to.cpp dock.cpp drop.cpp stand_drive.cpp
  DEPS apple::core apple::catalog apple::interfaces apple::runtime apple::robot apple::control apple::grasp apple::gripper
       apple::perception apple::nav
  PRIVATE_DEPS fmt::fmt)

apple_add_test(skills_targets_test SOURCES test/targets_test.cpp DEPS apple::skills)
apple_add_test(skills_stands_test SOURCES test/stands_test.cpp DEPS apple::skills)
apple_add_test(skills_pick_recipes_test SOURCES test/pick_recipes_test.cpp DEPS apple::skills)
apple_add_test(skills_pick_place_config_test SOURCES test/pick_place_config_test.cpp DEPS apple::skills)
apple_add_test(skills_state_machine_test SOURCES test/state_machine_test.cpp DEPS apple::skills)
# Against the simulator, through the executive's loop.
apple_add_test(skills_sim_pick_test SOURCES test/sim_pick_test.cpp DEPS apple::skills apple::executive apple::sim)
apple_add_test(skills_robustness_test SOURCES test/robustness_test.cpp DEPS apple::skills apple::executive apple::sim)
apple_add_test(skills_default_scenario_test SOURCES test/default_scenario_test.cpp DEPS apple::skills apple::executive apple::sim)
apple_add_test(skills_tick_allocation_test SOURCES test/tick_allocation_test.cpp
               DEPS apple::skills apple::executive apple::sim apple_allocation_counter)
apple_add_test(skills_drive_planner_test SOURCES test/drive_planner_test.cpp DEPS apple::skills)
# The truck skills on a kinematic truck (kinematic_truck.hpp), without the simulator.
apple_add_test(skills_line_drive_test SOURCES test/line_drive_test.cpp DEPS apple::skills)
apple_add_test(skills_drive_to_test SOURCES test/drive_to_test.cpp DEPS apple::skills)
