# interfaces: the hardware seams (arm, gripper, depth camera, lidar), header-only; their contract
# checks are in apple::testing.
apple_add_interface_library(interfaces DEPS apple::core)
