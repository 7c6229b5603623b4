apple_add_library(mission
  SOURCES config.cpp target.cpp pick_place.cpp pick_place_stacks.cpp pick_place_targets.cpp
  DEPS apple::core apple::robot apple::control apple::grasp apple::gripper apple::perception
  PRIVATE_DEPS fmt::fmt)
apple_add_library(mission_sim SOURCES sim_runner.cpp grasp_trial.cpp DEPS apple::mission apple::sim PRIVATE_DEPS fmt::fmt)

apple_add_test(mission_sim_pick_test SOURCES test/sim_pick_test.cpp DEPS apple::mission_sim)
apple_add_test(mission_target_test SOURCES test/target_test.cpp DEPS apple::mission)
apple_add_test(mission_robustness_test SOURCES test/robustness_test.cpp DEPS apple::mission_sim)
apple_add_test(mission_grasp_trial_test SOURCES test/grasp_trial_test.cpp DEPS apple::mission_sim)
apple_add_test(mission_default_scenario_test SOURCES test/default_scenario_test.cpp DEPS apple::mission_sim)
apple_add_test(mission_tick_allocation_test SOURCES test/tick_allocation_test.cpp DEPS apple::mission_sim apple_test_support)
apple_add_test(mission_state_machine_test SOURCES test/state_machine_test.cpp DEPS apple::mission)
