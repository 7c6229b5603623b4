# Target helpers: one per kind of target, so every target gets the same warnings and sanitizers.

set(APPLE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                   -Wnon-virtual-dtor -Woverloaded-virtual -Wnull-dereference)

function(_apple_common target)
  target_compile_options(${target} PRIVATE ${APPLE_WARNINGS})
  if(APPLE_SANITIZERS)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# Installs a library and exports it as apple::NAME (appleTargets: see the top-level CMakeLists.txt).
function(_apple_install_library target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT appleTargets)
endfunction()

# apple_add_library(NAME SOURCES ... DEPS ...): library apple_NAME, alias apple::NAME, public headers
# in include/apple/NAME, installed and exported. Its users get C++20 (cxx_std_20) with its headers.
function(apple_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(apple_${name} ${ARG_SOURCES})
  add_library(apple::${name} ALIAS apple_${name})
  target_include_directories(apple_${name} PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
                                                  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
                                           PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(apple_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(apple_${name} PUBLIC cxx_std_20)
  _apple_common(apple_${name})
  _apple_install_library(apple_${name} ${name})
endfunction()

# apple_add_interface_library(NAME DEPS ...): header-only library apple_NAME, alias apple::NAME,
# public headers in include/apple/NAME, installed and exported.
function(apple_add_interface_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_library(apple_${name} INTERFACE)
  add_library(apple::${name} ALIAS apple_${name})
  target_include_directories(apple_${name} INTERFACE "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
                                                     "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  target_link_libraries(apple_${name} INTERFACE ${ARG_DEPS})
  target_compile_features(apple_${name} INTERFACE cxx_std_20)
  _apple_install_library(apple_${name} ${name})
endfunction()

# apple_add_test(NAME SOURCES ... DEPS ... [TIMEOUT seconds]): a GoogleTest executable registered
# with CTest, 600 s allowed unless TIMEOUT says otherwise.
function(apple_add_test name)
  if(NOT APPLE_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE APPLE_SOURCE_ROOT="${APPLE_SOURCE_ROOT}")
  _apple_common(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

# apple_add_executable(NAME SOURCES ... DEPS ...): the `apple` program is installed to bin (not
# exported: nothing links it); other programs (apple_benchmarks) stay in the build tree.
function(apple_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE APPLE_SOURCE_ROOT="${APPLE_SOURCE_ROOT}")
  _apple_common(${name})
  if(name STREQUAL "apple")
    install(TARGETS ${name})
  endif()
endfunction()
