# runtime: the job seam that runs deliberation off the control tick; the only library that creates
# threads (include/apple/runtime/jobs.hpp).
find_package(Threads REQUIRED)

apple_add_library(runtime SOURCES jobs.cpp DEPS apple::core Threads::Threads)

apple_add_test(runtime_jobs_test SOURCES test/jobs_test.cpp DEPS apple::runtime apple_allocation_counter)
