# Helpers for tests only: never linked into a library or the apple program.
add_library(apple_test_support STATIC allocation_counter.cpp)
target_include_directories(apple_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
_apple_common(apple_test_support)
