apple_add_library(gripper SOURCES grasp_executor.cpp DEPS apple::core)

apple_add_test(gripper_grasp_executor_test SOURCES test/grasp_executor_test.cpp DEPS apple::gripper)
