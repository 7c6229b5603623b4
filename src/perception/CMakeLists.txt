# perception: PCD I/O, plane search, clustering, object (Algorithm 1) and pallet detection.
apple_add_library(perception
  SOURCES lzf.cpp pcd_io.cpp geometry2d.cpp clustering.cpp detector.cpp cluster_split.cpp synthetic.cpp
          evaluation.cpp pallet_detector.cpp pallet_scene.cpp fork_mask.cpp
  DEPS apple::core apple::catalog)

apple_add_test(perception_pcd_io_test SOURCES test/pcd_io_test.cpp DEPS apple::perception)
apple_add_test(perception_geometry2d_test SOURCES test/geometry2d_test.cpp DEPS apple::perception)
apple_add_test(perception_clustering_test SOURCES test/clustering_test.cpp DEPS apple::perception)
apple_add_test(perception_detector_test SOURCES test/detector_test.cpp DEPS apple::perception)
apple_add_test(perception_synthetic_test SOURCES test/synthetic_test.cpp DEPS apple::perception)
apple_add_test(perception_pallet_detector_test SOURCES test/pallet_detector_test.cpp DEPS apple::perception)

if(TARGET perception_pcd_io_test)
  # The LZF codec is internal; its test reaches it through the source directory.
  target_include_directories(perception_pcd_io_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(perception_pcd_io_test PRIVATE
    APPLE_PERCEPTION_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/test/fixtures")
endif()
