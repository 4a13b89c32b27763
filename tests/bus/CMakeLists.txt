hil_add_gtest(test_bus_frame SOURCES test_can_frame.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_transport_unit SOURCES test_transport_unit.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_can_link SOURCES test_can_link.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_json SOURCES test_json.cpp LIBS hil_json LABELS bus)
hil_add_gtest(test_bus_candump SOURCES test_candump.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_send_burst SOURCES test_send_burst.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_simbus_wait SOURCES test_simbus_wait.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_simbus_hold SOURCES test_simbus_hold.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_simbus_ring SOURCES test_simbus_ring.cpp LIBS hil_bus LABELS bus)
hil_add_gtest(test_bus_cpu_affinity SOURCES test_cpu_affinity.cpp LIBS hil_bus LABELS bus)

# bus_peer: the helper process of the multi-process transport tests.
add_executable(bus_peer bus_peer.cpp)
target_link_libraries(bus_peer PRIVATE hil_bus)
hil_project_target(bus_peer)

# The one transport suite, compiled once, instantiated twice: on simbus, and on SocketCAN
# (vcan0/vcan1). The SocketCAN cases report SKIPPED here when vcan is missing; the VM tier
# (tests/vm) runs test_bus_socketcan where vcan exists.
add_library(hil_transport_suite OBJECT transport_suite.cpp)
target_link_libraries(hil_transport_suite PUBLIC hil_bus GTest::gtest)
target_compile_definitions(hil_transport_suite PUBLIC HIL_BUS_PEER="$<TARGET_FILE:bus_peer>")
hil_project_target(hil_transport_suite)

hil_add_gtest(test_bus_simbus SOURCES suite_simbus.cpp LIBS hil_transport_suite LABELS bus)
add_dependencies(test_bus_simbus bus_peer)

add_executable(test_bus_socketcan suite_socketcan.cpp)
target_link_libraries(test_bus_socketcan PRIVATE hil_transport_suite GTest::gtest GTest::gtest_main)
hil_project_target(test_bus_socketcan)
add_dependencies(test_bus_socketcan bus_peer)
# Skipped cases show as skipped in ctest (not as passed); all SocketCAN cases share vcan0/vcan1.
gtest_discover_tests(test_bus_socketcan DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "bus;socketcan;unit" RESOURCE_LOCK vcan SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

add_subdirectory(dronecan)
add_subdirectory(cli)

# simbus's medium model and injected bus-off; the frame times come from the bus-load model.
hil_add_gtest(test_bus_simbus_model SOURCES test_simbus_model.cpp LIBS hil_bus hil_dronecan LABELS "bus;faults")

# Benchmark (not in ctest; `./hil bench` runs it): simbus round trip and throughput between two
# processes; `bench_simbus --bus=vcan0` measures SocketCAN.
add_executable(bench_simbus bench_simbus.cpp)
target_link_libraries(bench_simbus PRIVATE hil_bus benchmark::benchmark)
hil_project_target(bench_simbus)

# simbus's lifecycle: the last user removes a bus, a SIGKILLed one's segment is reclaimed.
hil_add_gtest(test_bus_simbus_lifecycle SOURCES test_simbus_lifecycle.cpp LIBS hil_bus LABELS "bus;simbus")

# hil_input: regular files within their size limit, decimal numbers, YAML as one document, the nearest
# known name of "did you mean".
hil_add_gtest(test_input SOURCES input/test_input.cpp input/test_nearest_name.cpp LIBS hil_input LABELS "bus;input")
