# Tests of the DroneCAN codec and catalog.
hil_add_gtest(test_dronecan
  SOURCES test_crc_bits.cpp test_frames.cpp test_reassembler.cpp test_messages.cpp test_signatures.cpp test_node.cpp
  LIBS hil_dronecan
  LABELS bus dronecan)
# The tests read the project's own DSDL files from the source tree (never from outside the checkout).
target_compile_definitions(test_dronecan PRIVATE HIL_DSDL_DIR="${HIL_DSDL_DIR}")
