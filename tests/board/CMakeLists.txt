# The board in the loop (label board): hil-controller started first as a standalone service, then the
# harness against it (docs/board-in-the-loop.md).
# - fake_controller: a node that claims to be hil-controller but is wrong in one way (the refusals);
# - test_board_services: the built hil-controller on a private simbus through the harness's
#   ControllerLink (the same client hil params and hil run use): GetSet, ExecuteOpcode, RestartNode,
#   sessions, the in-flight rule, round-trip times;
# - board.tier_simbus: board-tier.sh on a named simbus (fig8, fig9, hover back to back against one
#   process, a sweep that changes parameters, a restart and a stop mid-run, the refusals, hil params,
#   hil judge).
# - board.tier_vcan: the same script on vcan0 in the VM tier (takeoff.yaml and the refusals);
# - on real CAN controller drivers, hil-controller alone on can1: part of vm_realcan (tests/vm).
add_executable(fake_controller fake_controller.cpp)
target_link_libraries(fake_controller PRIVATE hil_controller_node)
hil_project_target(fake_controller)

hil_add_gtest(test_board_services SOURCES test_board_services.cpp LIBS hil_harness_core LABELS "board;integration")
target_compile_definitions(test_board_services PRIVATE HIL_CONTROLLER_BIN="$<TARGET_FILE:hil-controller>"
  HIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_board_services hil-controller)

set(board_args $<TARGET_FILE:hil> $<TARGET_FILE:hil-controller> $<TARGET_FILE:fake_controller> ${CMAKE_SOURCE_DIR})
add_test(NAME board.tier_simbus
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board-tier.sh ${board_args} ${CMAKE_CURRENT_BINARY_DIR}/tier-simbus)
set_tests_properties(board.tier_simbus PROPERTIES LABELS "board;integration" TIMEOUT 600 PROCESSORS 2)

# The same on SocketCAN vcan0 in the VM tier (emulated: a 5 s takeoff and the refusals; label vm).
add_test(NAME board.tier_vcan
         COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/socketcan-tier.sh --command --
                 ${CMAKE_CURRENT_SOURCE_DIR}/board-tier.sh --bus vcan0 --parts 1,4
                 --scenarios ${CMAKE_CURRENT_SOURCE_DIR}/takeoff.yaml
                 ${board_args} /tmp/board-tier-vcan)
set_tests_properties(board.tier_vcan PROPERTIES
  LABELS "vm;socketcan;board" SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan TIMEOUT 1200 COST 40)
