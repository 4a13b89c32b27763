# Tests of the vehicle tools against the real binaries on a private simbus:
# - hil preflight against a real-time hil-plant and hil-controller: a complete bus (exit 0), an ESC
#   node missing, an unhealthy node, a flooded bus (each named, exit 1);
# - hil gcs --script playing fig8's ground_station list as its own process gives the same verdicts
#   as the scenario run with the plant's scripted ground station;
# - hil gcs commands (arm then hover) against the real-time stack.
add_executable(bus_flood bus_flood.cpp)
target_link_libraries(bus_flood PRIVATE hil_bus)
hil_project_target(bus_flood)

hil_add_gtest(test_vehicle_tools SOURCES test_vehicle_tools.cpp LIBS hil_harness_core LABELS vehicle)

set(stack $<TARGET_FILE:hil> $<TARGET_FILE:hil-plant> $<TARGET_FILE:hil-controller> $<TARGET_FILE:bus_flood>
    ${CMAKE_CURRENT_SOURCE_DIR}/idle_world.yaml ${CMAKE_SOURCE_DIR}/controller/params/pelican.yaml)
foreach(case complete esc_missing unhealthy busy gcs_commands)
  add_test(NAME vehicle.preflight.${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stack.sh ${case} ${stack} ${CMAKE_CURRENT_BINARY_DIR}/runs/${case})
  set_tests_properties(vehicle.preflight.${case} PROPERTIES LABELS "vehicle;integration" TIMEOUT 120)
endforeach()
set_tests_properties(vehicle.preflight.gcs_commands PROPERTIES LABELS "vehicle;integration;gcs")
add_test(NAME vehicle.gcs_script_fig8
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gcs_script.sh $<TARGET_FILE:hil>
                 ${CMAKE_SOURCE_DIR}/scenarios/fig8_wall_contact.yaml ${CMAKE_CURRENT_BINARY_DIR}/runs/gcs_script)
set_tests_properties(vehicle.gcs_script_fig8 PROPERTIES LABELS "vehicle;integration;gcs" TIMEOUT 600 PROCESSORS 2)
add_test(NAME vehicle.controller_rt_flags
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rt_flags.sh $<TARGET_FILE:hil-controller>
                 ${CMAKE_SOURCE_DIR}/controller/params/pelican.yaml)
set_tests_properties(vehicle.controller_rt_flags PROPERTIES LABELS "vehicle;controller" SKIP_RETURN_CODE 77 TIMEOUT 60)
if(HIL_SANITIZE)
  # ASan turns mlockall into a no-op that succeeds: rt_flags.sh leaves out the --lock-memory case.
  set_tests_properties(vehicle.controller_rt_flags PROPERTIES ENVIRONMENT HIL_SANITIZED=1)
endif()
