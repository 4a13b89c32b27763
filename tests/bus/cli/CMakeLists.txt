# The command-line conventions of the three binaries (bus/cli): "did you mean", the version text,
# defaults in --help, -q/-v and the one log format.
hil_add_gtest(test_bus_cli SOURCES test_cli.cpp LIBS hil_cli hil_build_info spdlog::spdlog LABELS "bus;cli")
