# plot: line plots as PNG (axes, ticks, labels, legend) for the pictures runs and evaluations leave.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

apple_add_library(plot SOURCES line_plot.cpp PRIVATE_DEPS PkgConfig::CAIRO fmt::fmt)

apple_add_test(plot_line_plot_test SOURCES test/line_plot_test.cpp DEPS apple::plot PkgConfig::CAIRO)
