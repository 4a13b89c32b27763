# hil_bus: CAN frames, transports (SocketCAN, simbus), candump logs, the DroneCAN codec and the
# message catalog. No dependency on controller/ or plant/.
add_library(hil_bus STATIC
  src/can_frame.cpp
  src/can_link.cpp
  src/candump.cpp
  src/cpu_affinity.cpp
  src/error_event.cpp
  src/simbus.cpp
  src/socketcan.cpp
  src/transport.cpp
)
target_include_directories(hil_bus PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_bus PUBLIC Threads::Threads hil_json)  # can_link_json
hil_project_target(hil_bus)

set_target_properties(hil_bus PROPERTIES EXPORT_NAME bus)
install(TARGETS hil_bus EXPORT hilTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# hil_preset: the shared vehicle preset (header only, preset/include/hil/preset/vehicle.hpp, nodes.hpp): the
# one definition of the physical numbers and node IDs the controller and the plant both use.
add_library(hil_preset INTERFACE)
target_include_directories(hil_preset INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/preset/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(hil_preset PROPERTIES EXPORT_NAME preset)
install(TARGETS hil_preset EXPORT hilTargets)
install(DIRECTORY preset/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(dronecan)
add_subdirectory(cli)
add_subdirectory(input)

# hil_json: JSON as the project writes and reads it (header only, json/include/hil/json/json.hpp,
# on nlohmann-json): key order kept, one layout, the numbers' and non-finite values' rules, parse
# errors naming file, line and column.
add_library(hil_json INTERFACE)
target_include_directories(hil_json INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/json/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_json INTERFACE nlohmann_json::nlohmann_json)
set_target_properties(hil_json PROPERTIES EXPORT_NAME json)
install(TARGETS hil_json EXPORT hilTargets)
install(DIRECTORY json/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
