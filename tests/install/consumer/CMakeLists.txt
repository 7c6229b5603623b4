# A downstream project of an installed apple (tests/install/install_test.sh): nothing but
# find_package(apple), with CMAKE_PREFIX_PATH at the install prefix.
cmake_minimum_required(VERSION 3.22)
project(apple_consumer LANGUAGES CXX)

find_package(apple 0.1 REQUIRED)
message(STATUS "apple ${apple_VERSION} from ${apple_DIR}")

add_executable(apple_consumer main.cpp)
target_link_libraries(apple_consumer PRIVATE apple::robot apple::hqp apple::sim apple::skills)
