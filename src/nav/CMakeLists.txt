# nav: the truck's navigation (docs/nav.md): its kinematics and wheel odometry, the NDT occupancy
# map with its 2D grid and files, D2D registration, the particle filter's parts, the likelihood-field
# MCL baseline, scan points and path following; the localization, planning, smoothing, tracking and
# docking of the truck issues come here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
apple_add_library(nav
  SOURCES tricycle.cpp particles.cpp pure_pursuit.cpp scan_points.cpp ndt_gaussian.cpp ndt_map.cpp scan_ndt.cpp
          occupancy_grid.cpp ndt_map_io.cpp ndt_registration.cpp ndt_mapper.cpp ndt_mcl.cpp distance_transform.cpp
          likelihood_field.cpp likelihood_field_mcl.cpp footprint.cpp curvature_spiral.cpp lattice.cpp lattice_io.cpp collision_grid.cpp free_space_costs.cpp lattice_planner.cpp
          clearance_field.cpp smoothing_problem.cpp smoothing_interior_point.cpp smoothing_ipopt.cpp path_smoother.cpp timed_path.cpp mpc_tracker.cpp
          pallet_docking.cpp truck_localizer.cpp
  DEPS apple::core apple::interfaces apple::hqp
  PRIVATE_DEPS apple::perception fmt::fmt nlohmann_json::nlohmann_json PkgConfig::IPOPT)

apple_add_test(nav_tricycle_test SOURCES test/tricycle_test.cpp DEPS apple::nav)
apple_add_test(nav_particles_test SOURCES test/particles_test.cpp DEPS apple::nav)
apple_add_test(nav_pure_pursuit_test SOURCES test/pure_pursuit_test.cpp DEPS apple::nav)
apple_add_test(nav_scan_points_input_test SOURCES test/scan_points_input_test.cpp DEPS apple::nav)
apple_add_test(nav_ndt_gaussian_test SOURCES test/ndt_gaussian_test.cpp DEPS apple::nav)
apple_add_test(nav_voxel_grid_test SOURCES test/voxel_grid_test.cpp DEPS apple::nav)
apple_add_test(nav_ndt_map_test SOURCES test/ndt_map_test.cpp DEPS apple::nav apple_box_world apple_allocation_counter)
apple_add_test(nav_occupancy_grid_test SOURCES test/occupancy_grid_test.cpp DEPS apple::nav apple_box_world)
apple_add_test(nav_ndt_map_io_test SOURCES test/ndt_map_io_test.cpp DEPS apple::nav apple::perception apple_box_world)
apple_add_test(nav_ndt_registration_test SOURCES test/ndt_registration_test.cpp DEPS apple::nav apple_box_world)
apple_add_test(nav_ndt_mcl_test SOURCES test/ndt_mcl_test.cpp DEPS apple::nav apple_box_world)
apple_add_test(nav_likelihood_field_test SOURCES test/likelihood_field_test.cpp DEPS apple::nav apple_box_world apple_allocation_counter)
apple_add_test(nav_curvature_spiral_test SOURCES test/curvature_spiral_test.cpp DEPS apple::nav)
apple_add_test(nav_lattice_test SOURCES test/lattice_test.cpp DEPS apple::nav)
apple_add_test(nav_lattice_io_test SOURCES test/lattice_io_test.cpp DEPS apple::nav nlohmann_json::nlohmann_json)
apple_add_test(nav_lattice_planner_test SOURCES test/lattice_planner_test.cpp DEPS apple::nav)
apple_add_test(nav_collision_grid_test SOURCES test/collision_grid_test.cpp DEPS apple::nav)
apple_add_test(nav_smoothing_problem_test SOURCES test/smoothing_problem_test.cpp DEPS apple::nav)
apple_add_test(nav_smoothing_interior_point_test SOURCES test/smoothing_interior_point_test.cpp DEPS apple::nav)
apple_add_test(nav_path_smoother_test SOURCES test/path_smoother_test.cpp DEPS apple::nav)
apple_add_test(nav_clearance_field_test SOURCES test/clearance_field_test.cpp DEPS apple::nav)
apple_add_test(nav_mpc_tracker_test SOURCES test/mpc_tracker_test.cpp DEPS apple::nav)
apple_add_test(nav_timed_path_test SOURCES test/timed_path_test.cpp DEPS apple::nav)
apple_add_test(nav_pallet_docking_test SOURCES test/pallet_docking_test.cpp DEPS apple::nav)
