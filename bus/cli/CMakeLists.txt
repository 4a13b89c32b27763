# hil_cli: the command-line conventions of the three binaries (hil, hil-plant, hil-controller):
# --version with the VCS commit, -q/-v and the one log format (spdlog on stderr), exit 2 on bad
# usage with "did you mean" for a mistyped option, defaults shown in --help. docs/development.md
# ("Command-line conventions") describes them for users. Not installed: only the binaries use it.
add_library(hil_cli STATIC src/log.cpp src/conventions.cpp)
target_include_directories(hil_cli PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hil_cli PUBLIC CLI11::CLI11 PRIVATE spdlog::spdlog hil_build_info hil_input)
hil_project_target(hil_cli)
