# A downstream project of the installed hil package: what a user's own tool builds against.
cmake_minimum_required(VERSION 3.25)
project(hil_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hil 0.1 REQUIRED)

add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE hil::dronecan hil::control_params hil::plant_world)
target_compile_options(downstream PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_compile_definitions(downstream PRIVATE
  HIL_PARAMS_FILE="${hil_PARAMS_DIR}/pelican.yaml"
  HIL_WORLD_FILE="${hil_WORLDS_DIR}/wall_contact.yaml"
  HIL_DSDL_DIR="${hil_DSDL_DIR}")
