# eval: evaluations in simulation behind `apple eval` (randomized grasp trials) and `apple map build`
# (the mapping drive).
apple_add_library(eval SOURCES grasp_trial.cpp route_drive.cpp trajectory_error.cpp mapping_drive.cpp localize_drive.cpp plan_queries.cpp localized_truck.cpp tracking_drive.cpp dock_trials.cpp stand_trials.cpp
  DEPS apple::core apple::catalog apple::interfaces apple::robot apple::hqp apple::control apple::grasp apple::gripper apple::perception apple::runtime apple::skills apple::executive apple::sim apple::nav
  PRIVATE_DEPS fmt::fmt)

apple_add_test(eval_grasp_trial_test SOURCES test/grasp_trial_test.cpp DEPS apple::eval)
# The drives in simulation map their hall first and run whole trials: under the sanitizers, with
# another test beside them, they take 5-12 minutes, past the default 600 s.
apple_add_test(eval_mapping_drive_test TIMEOUT 1200 SOURCES test/mapping_drive_test.cpp DEPS apple::eval apple::nav apple::sim fmt::fmt)
apple_add_test(eval_localize_drive_test TIMEOUT 1200 SOURCES test/localize_drive_test.cpp DEPS apple::eval apple::nav apple::sim fmt::fmt)
apple_add_test(eval_plan_queries_test SOURCES test/plan_queries_test.cpp DEPS apple::eval apple::nav apple::sim)
apple_add_test(eval_tracking_drive_test TIMEOUT 1200 SOURCES test/tracking_drive_test.cpp DEPS apple::eval apple::nav apple::sim)
apple_add_test(eval_dock_trials_test TIMEOUT 1200 SOURCES test/dock_trials_test.cpp DEPS apple::eval apple::nav apple::sim)
apple_add_test(eval_stand_trials_test TIMEOUT 1200 SOURCES test/stand_trials_test.cpp DEPS apple::eval apple::nav apple::sim)
