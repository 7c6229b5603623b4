apple_add_library(executive SOURCES skill_loop.cpp DEPS apple::interfaces apple::runtime apple::skills PRIVATE_DEPS fmt::fmt)
