# robot: the kinematic model from URDF, forward kinematics, Jacobians, link capsules; the KDL adapter.
apple_add_library(robot
  SOURCES model.cpp kinematics.cpp
  DEPS apple::core
  PRIVATE_DEPS urdfdom::urdfdom_model console_bridge::console_bridge)

# orocos-kdl adapter: the reference of the kinematics tests and benchmark.
apple_add_library(robot_kdl
  SOURCES kdl_chain.cpp
  DEPS apple::robot orocos-kdl
  PRIVATE_DEPS urdfdom::urdfdom_model)

apple_add_test(robot_model_test SOURCES test/model_test.cpp DEPS apple::robot)
apple_add_test(robot_kinematics_test SOURCES test/kinematics_test.cpp DEPS apple::robot apple::robot_kdl apple::testing apple_allocation_counter)
apple_add_test(robot_other_arms_test SOURCES test/other_arms_test.cpp DEPS apple::robot apple::robot_kdl apple::testing)
