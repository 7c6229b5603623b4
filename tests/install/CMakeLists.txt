# install_consumer_test: installs this build into a prefix (<build>/install_test/prefix), builds and
# runs a find_package(apple) consumer against it, and runs the installed `apple run` from a
# temporary folder outside the source tree (install_test.sh).
add_test(NAME install_consumer_test
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${CMAKE_COMMAND}" "${PROJECT_BINARY_DIR}"
          "${CMAKE_CURRENT_SOURCE_DIR}/consumer" "${CMAKE_CXX_COMPILER}" "${CMAKE_CXX_COMPILER_LAUNCHER}")
set_tests_properties(install_consumer_test PROPERTIES TIMEOUT 900 LABELS install)
