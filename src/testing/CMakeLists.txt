# Test fixtures and the driver contract checks (include/apple/testing): for tests, benchmarks and
# hardware adapters' own tests, never linked into a capability library. The contract headers are
# header-only and need GTest from whoever includes them.
apple_add_library(testing
  SOURCES example_stacks.cpp grasp_scene.cpp
  DEPS apple::hqp apple::control apple::interfaces)
apple_add_test(testing_example_stacks_test SOURCES test/example_stacks_test.cpp DEPS apple::testing)

# Counts operator new (allocation_counter.hpp). Its own target: it replaces the global operator
# new, which only a test binary may do.
add_library(apple_allocation_counter STATIC allocation_counter.cpp)
target_include_directories(apple_allocation_counter PUBLIC "${PROJECT_SOURCE_DIR}/include")
_apple_common(apple_allocation_counter)
