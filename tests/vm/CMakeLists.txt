# The VM tier: SocketCAN cases on a real kernel with vcan, in a qemu VM when the host has no CAN
# (run-in-vm.sh), directly where vcan exists. Skipped (77) when the VM cannot start, except in CI.
add_test(NAME vm_socketcan
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/socketcan-tier.sh $<TARGET_FILE:test_bus_socketcan>)
set_tests_properties(vm_socketcan PROPERTIES
  LABELS "vm;socketcan;bus" SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan TIMEOUT 1200)

# The real-CAN tier: the stack over real CAN controller drivers (emulated SJA1000s: can0 + can1 on
# the vehicle bus, can2 + can3 on the instrument bus; classic CAN at 1 Mbit/s, txqueuelen 10): the
# SocketCAN transport suite on them, hil preflight and hil run's refusals against the driver, and
# fig8 and fig9 with hil-plant on can0/can2, hil-controller on can1, every frame accounted for
# (tests/vm/realcan-tier.sh; its time: docs/can-bus.md), then the board in the loop on them:
# hil-controller started alone on can1, a short scenario and the refusals against it (label board).
# No RESOURCE_LOCK: its VM has its own
# interfaces and never touches the host's vcan, so it may overlap the other VM tiers.
add_test(NAME vm_realcan
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/realcan-tier.sh --board $<TARGET_FILE:hil-controller> $<TARGET_FILE:fake_controller>
          $<TARGET_FILE:hil> $<TARGET_FILE:test_bus_socketcan>
          ${CMAKE_SOURCE_DIR}/scenarios/fig8_wall_contact.yaml ${CMAKE_SOURCE_DIR}/scenarios/fig9_human_push.yaml)
set_tests_properties(vm_realcan PROPERTIES
  LABELS "vm;realcan;socketcan;board" SKIP_RETURN_CODE 77 TIMEOUT 1800 COST 150)
