apple_add_library(core
  SOURCES status.cpp log.cpp config.cpp se3.cpp distance.cpp
  DEPS Eigen3::Eigen fmt::fmt
  PRIVATE_DEPS spdlog::spdlog yaml-cpp)

apple_add_test(core_config_test SOURCES test/config_test.cpp DEPS apple::core)
apple_add_test(core_distance_test SOURCES test/distance_test.cpp DEPS apple::core)
apple_add_test(core_se3_test SOURCES test/se3_test.cpp DEPS apple::core)
apple_add_test(core_status_log_test SOURCES test/status_log_test.cpp DEPS apple::core)
