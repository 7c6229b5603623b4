# gripper: grasp execution (the smart grasp: LT/MT/UT, belt pull-in) and the finger geometry.
apple_add_library(gripper SOURCES grasp_executor.cpp finger_geometry.cpp DEPS apple::core apple::interfaces apple::catalog)

apple_add_test(gripper_grasp_executor_test SOURCES test/grasp_executor_test.cpp DEPS apple::gripper)
apple_add_test(gripper_finger_geometry_test SOURCES test/finger_geometry_test.cpp DEPS apple::gripper)
