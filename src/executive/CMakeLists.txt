# executive: runs skills over the hardware interfaces (SkillLoop); the whole mission comes here.
apple_add_library(executive SOURCES skill_loop.cpp truck_loop.cpp DEPS apple::core apple::interfaces apple::runtime apple::nav apple::skills PRIVATE_DEPS fmt::fmt)

apple_add_test(executive_truck_loop_test SOURCES test/truck_loop_test.cpp DEPS apple::executive)
