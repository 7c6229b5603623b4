# catalog: the world facts (pallets, goods, truck, gripper geometry, capsule groups) from a data file.
apple_add_library(catalog SOURCES catalog.cpp DEPS apple::core PRIVATE_DEPS fmt::fmt)

apple_add_test(catalog_test SOURCES test/catalog_test.cpp DEPS apple::catalog)
