# The hardware seams, header-only: their contract checks are in apple::testing.
apple_add_interface_library(interfaces DEPS apple::core)
