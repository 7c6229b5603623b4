# hqp: the hierarchical least-squares solver, its oracle and the stack file format; knows no robot.
apple_add_library(hqp
  SOURCES solver.cpp load_stack.cpp validate.cpp stack.cpp reference.cpp stack_io.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

apple_add_test(hqp_solver_test SOURCES test/solver_test.cpp DEPS apple::hqp apple::testing)
apple_add_test(hqp_solver_scaling_test SOURCES test/solver_scaling_test.cpp DEPS apple::hqp apple::testing)
apple_add_test(hqp_reference_test SOURCES test/reference_test.cpp DEPS apple::hqp)
apple_add_test(hqp_stack_io_test SOURCES test/stack_io_test.cpp DEPS apple::hqp apple::testing)

# The allocation test compiles the solver itself with Eigen's runtime malloc check armed (the
# check is inline in Eigen's headers, so the library's own objects would not carry it).
apple_add_test(hqp_solver_malloc_test
  SOURCES test/solver_malloc_test.cpp solver.cpp load_stack.cpp validate.cpp stack.cpp
          "${PROJECT_SOURCE_DIR}/src/testing/example_stacks.cpp"
  DEPS Eigen3::Eigen apple_allocation_counter)
if(TARGET hqp_solver_malloc_test)
  # -UNDEBUG: the malloc check is an eigen_assert, compiled out in Release otherwise.
  target_compile_definitions(hqp_solver_malloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(hqp_solver_malloc_test PRIVATE -UNDEBUG)
  target_include_directories(hqp_solver_malloc_test PRIVATE "${PROJECT_SOURCE_DIR}/include"
                                                            "${CMAKE_CURRENT_SOURCE_DIR}")
endif()
