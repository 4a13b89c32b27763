# The VM tier: SocketCAN cases on a real kernel with vcan, in a qemu VM when the host has no CAN
# (run-in-vm.sh), directly where vcan exists. Skipped (77) when the VM cannot start, except in CI.
add_test(NAME vm_socketcan
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/socketcan-tier.sh $<TARGET_FILE:test_bus_socketcan>)
set_tests_properties(vm_socketcan PROPERTIES
  LABELS "vm;socketcan;bus" SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan TIMEOUT 1200)
