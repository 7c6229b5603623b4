# plot: line plots as PNG (axes, ticks, labels, legend) for the pictures runs and evaluations leave.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

apple_add_library(plot SOURCES line_plot.cpp PRIVATE_DEPS PkgConfig::CAIRO fmt::fmt)

apple_add_test(plot_line_plot_test SOURCES test/line_plot_test.cpp DEPS apple::plot PkgConfig::CAIRO)
if(APPLE_BUILD_TESTS)
  set_tests_properties(plot_line_plot_test PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/test/lsan_fontconfig.supp:print_suppressions=0")
endif()
