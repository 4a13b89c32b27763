hil_add_gtest(test_bus_frame SOURCES test_can_frame.cpp LIBS hil_bus LABELS bus)
add_subdirectory(dronecan)
