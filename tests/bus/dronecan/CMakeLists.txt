# Tests of the DroneCAN codec, catalog, node runtime and bus-load model.
hil_add_gtest(test_dronecan
  SOURCES test_crc_bits.cpp test_frames.cpp test_reassembler.cpp test_messages.cpp test_signatures.cpp
          test_node.cpp test_bus_load.cpp test_param_types.cpp
  LIBS hil_dronecan
  LABELS bus dronecan)
# The tests read the project's own DSDL files from the source tree (never from outside the checkout).
target_compile_definitions(test_dronecan PRIVATE HIL_DSDL_DIR="${HIL_DSDL_DIR}"
  HIL_STANDARD_DSDL_DIR="${HIL_STANDARD_DSDL_DIR}")

# `hil decode` and `hil bus-load` through the CLI (the built `hil`).
if(TARGET hil)
  set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_cli.sh)
  set(sample ${CMAKE_CURRENT_SOURCE_DIR}/data/sample.log)
  function(hil_cli_test name code regex)
    add_test(NAME ${name} COMMAND sh ${expect} ${code} "${regex}" $<TARGET_FILE:hil> ${ARGN})
    set_tests_properties(${name} PROPERTIES LABELS "cli;dronecan")
  endfunction()
  hil_cli_test(cli_bus_load_default 0 "under by 3\\.51 percentage points" bus-load)
  hil_cli_test(cli_bus_load_over 1 "OVER by 42\\.98 percentage points" bus-load --bitrate 500000)
  hil_cli_test(cli_bus_load_fd 0 "CAN FD, 1000 kbit/s \\(data phase 4000 kbit/s\\)" bus-load --fd --data-bitrate 4000000)
  hil_cli_test(cli_bus_load_bad_option 2 "" bus-load --data-bitrate 4000000)
  hil_cli_test(cli_decode_text 0
    "^1700000000\\.000000 vcan0 30 -> \\* hil\\.sensors\\.ImuSample tid 0 prio 8: timestamp_us=1000 angular_velocity_B=\\[0\\.5,-0\\.25,0\\]"
    decode ${sample})
  hil_cli_test(cli_decode_std_types 0 "vcan0 1 -> \\* uavcan\\.equipment\\.esc\\.RawCommand tid 3 prio 16: cmd=\\[0,2000,-1,8191\\]" decode ${sample})
  hil_cli_test(cli_decode_crc 0 "rejected 30 -> \\* hil\\.sensors\\.ImuSample tid 1 0850781E#0000000000000041 \\(CRC mismatch\\)" decode ${sample})
  hil_cli_test(cli_decode_raw 0 "vcan0 raw 123#DEADBEEF \\(11-bit frame, not DroneCAN\\)" decode ${sample})
  hil_cli_test(cli_decode_bad_line 0 "sample\\.log:4: not a candump line" decode ${sample})
  hil_cli_test(cli_decode_incomplete 0 "ImuSample tid 2: INCOMPLETE at end of log" decode ${sample})
  hil_cli_test(cli_decode_instrument_bus 0 "vcan1 50 -> \\* hil\\.sensors\\.Wrench .*force_S=\\[1,2,3\\]" decode ${sample})
  hil_cli_test(cli_decode_json 0
    "^\\{\"line\":7,\"t\":1700000000\\.0,\"t_us\":1700000000000000,\"bus\":\"vcan0\",\"what\":\"transfer\",\"src\":30,\"dst\":null,\"kind\":\"message\",\"dtid\":20600,\"type\":\"hil\\.sensors\\.ImuSample\""
    decode --json ${sample})
  hil_cli_test(cli_decode_missing_file 2 "" decode ${CMAKE_CURRENT_SOURCE_DIR}/data/no-such-file.log)
  hil_cli_test(cli_decode_directory 2 "" decode ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()

# Benchmark (not a ctest test; `./hil bench` runs every bench_*).
add_executable(bench_dronecan bench_dronecan.cpp)
target_link_libraries(bench_dronecan PRIVATE hil_dronecan benchmark::benchmark)
hil_project_target(bench_dronecan)
