# Unit tests of plant/. Closed forms are written in the tests, independently of the plant's code.
hil_add_gtest(test_plant
  SOURCES test_noise.cpp test_dynamics.cpp test_motors_esc.cpp test_sensors.cpp test_contact.cpp
          test_pushes.cpp test_determinism.cpp test_extremes.cpp
  LIBS hil_plant_model
  LABELS plant)

# Replaces global operator new to count allocations during step(): its own binary.
hil_add_gtest(test_plant_no_alloc SOURCES test_no_alloc.cpp LIBS hil_plant_model LABELS plant)
target_include_directories(test_plant_no_alloc PRIVATE ${PROJECT_SOURCE_DIR}/plant/src)

hil_add_gtest(test_plant_world
  SOURCES test_world_file.cpp test_world_keys.cpp
  LIBS hil_plant_world
  LABELS plant)
target_compile_definitions(test_plant_world PRIVATE HIL_PLANT_WORLDS_DIR="${PROJECT_SOURCE_DIR}/plant/worlds")

# Benchmark (not in ctest; `./hil bench` runs it). It also times the Simbody realisation alone through
# the library's internal header, for the split of the step cost.
add_executable(bench_plant bench_plant.cpp)
target_include_directories(bench_plant PRIVATE ${PROJECT_SOURCE_DIR}/plant/src)
target_link_libraries(bench_plant PRIVATE hil_plant_model benchmark::benchmark)
hil_project_target(bench_plant)

# hil-plant through the bus: the built binary, a scripted controller node and a recorder endpoint.
hil_add_gtest(test_plant_bin SOURCES test_plant_bin.cpp LIBS hil_dronecan hil_preset hil_json LABELS "plant;integration")
target_compile_definitions(test_plant_bin PRIVATE HIL_PLANT_BIN="$<TARGET_FILE:hil-plant>")
add_dependencies(test_plant_bin hil-plant)

# Units of the hil-plant shell, and its per-step no-allocation check (own binary: replaces operator new).
hil_add_gtest(test_plant_node SOURCES test_plant_node.cpp LIBS hil_plant_node hil_json LABELS plant)
hil_add_gtest(test_plant_node_no_alloc SOURCES test_plant_node_no_alloc.cpp LIBS hil_plant_node LABELS plant)

# Benchmark of hil-plant's loop (not in ctest): the per-step cost split and lockstep with a peer.
add_executable(bench_plant_loop bench_plant_loop.cpp)
target_link_libraries(bench_plant_loop PRIVATE hil_plant_node hil_json benchmark::benchmark)
target_compile_definitions(bench_plant_loop PRIVATE HIL_PLANT_WORLDS_DIR="${PROJECT_SOURCE_DIR}/plant/worlds"
                                                    HIL_PLANT_BIN="$<TARGET_FILE:hil-plant>")
add_dependencies(bench_plant_loop hil-plant)
hil_project_target(bench_plant_loop)

# The same over SocketCAN: skipped (with the reason) where vcan is missing; the VM tier runs it.
add_executable(test_plant_bin_socketcan test_plant_bin_socketcan.cpp)
target_link_libraries(test_plant_bin_socketcan PRIVATE hil_dronecan hil_preset hil_json GTest::gtest GTest::gtest_main)
target_compile_definitions(test_plant_bin_socketcan PRIVATE HIL_PLANT_BIN="$<TARGET_FILE:hil-plant>")
add_dependencies(test_plant_bin_socketcan hil-plant)
hil_project_target(test_plant_bin_socketcan)
gtest_discover_tests(test_plant_bin_socketcan DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "plant;socketcan;unit" RESOURCE_LOCK vcan SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
add_test(NAME vm_plant_lockstep
  COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/socketcan-tier.sh $<TARGET_FILE:test_plant_bin_socketcan>)
set_tests_properties(vm_plant_lockstep PROPERTIES
  LABELS "vm;socketcan;plant" SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan TIMEOUT 1200
  # It checks that every sample is answered before the next as a third socket sees the wire: one CPU.
  ENVIRONMENT HIL_VM_SMP=1)


# The fault layer of hil-plant: the schema's errors, and each fault through a simbus to an
# independent DroneCAN receiver whose counters must equal the injector's predictions.
hil_add_gtest(test_plant_faults SOURCES test_faults.cpp LIBS hil_plant_node LABELS "plant;faults")
# The whole lockstep loop, PlantLoop::run() with every fault kind active, allocates nothing (own binary).
hil_add_gtest(test_plant_loop_no_alloc SOURCES test_plant_loop_no_alloc.cpp LIBS hil_plant_node LABELS "plant;faults")
