# control: tasks, task stacks as values, the HQP arm controller.
apple_add_library(control
  SOURCES task.cpp task_stack.cpp task_library.cpp distance_tasks.cpp joint_bounds.cpp arm_controller.cpp
  DEPS apple::core apple::robot apple::hqp)

apple_add_test(control_task_library_test SOURCES test/task_library_test.cpp DEPS apple::control)
apple_add_test(control_arm_controller_test SOURCES test/arm_controller_test.cpp
               DEPS apple::control apple_allocation_counter)
apple_add_test(control_grasp_closed_loop_test SOURCES test/grasp_closed_loop_test.cpp DEPS apple::control apple::testing)
apple_add_test(control_other_arms_test SOURCES test/other_arms_controller_test.cpp DEPS apple::control apple::testing)
