# grasp: grasp intervals as data, their membership test and their tasks.
apple_add_library(grasp SOURCES interval.cpp DEPS apple::core apple::control)

apple_add_test(grasp_interval_test SOURCES test/interval_test.cpp DEPS apple::grasp)
