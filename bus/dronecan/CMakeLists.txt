# hil_failsafe_codes: the failsafe reasons and actions of hil.interaction.State (header only,
# codes/include/hil/dronecan/failsafe_codes.hpp): the one table the controller, the wire type, the
# harness and the docs use. No dependency: the pure control library includes it too.
add_library(hil_failsafe_codes INTERFACE)
target_include_directories(hil_failsafe_codes INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/codes/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(hil_failsafe_codes PROPERTIES EXPORT_NAME failsafe_codes)
install(TARGETS hil_failsafe_codes EXPORT hilTargets)
install(DIRECTORY codes/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# hil_dronecan: the DroneCAN (UAVCAN v0) codec and the vehicle message catalog, on top of hil_bus.
# No allocation, clock or I/O on the per-frame paths; the DSDL parser (dsdl.cpp) is for load/test time.
add_library(hil_dronecan STATIC
  src/can_id.cpp
  src/codec_status.cpp
  src/transfer.cpp
  src/reassembler.cpp
  src/dsdl.cpp
  src/standard_types.cpp
  src/hil_types.cpp
  src/param_types.cpp
  src/catalog.cpp
  src/node.cpp
  src/bus_load.cpp
  src/format.cpp
)
target_include_directories(hil_dronecan PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_dronecan PUBLIC hil_bus hil_build_info hil_failsafe_codes hil_preset hil_json)  # hil_json: fields_json
hil_project_target(hil_dronecan)

# hil_build_info: this build's version and VCS commit (cmake/HilBuildInfo.cmake generates the source).
include(HilBuildInfo)
add_library(hil_build_info STATIC ${CMAKE_BINARY_DIR}/generated/build_info.cpp)
target_include_directories(hil_build_info PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_build_info PUBLIC hil_bus)
hil_project_target(hil_build_info)

# The project's own DSDL definitions (namespace `hil`), for tests and tools.
set(HIL_DSDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../dsdl CACHE INTERNAL "The project's DSDL folder")
# Copies of the standard DroneCAN definitions the project uses (MIT, see dsdl/LICENSE), for tests.
set(HIL_STANDARD_DSDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/dsdl CACHE INTERNAL "The standard DSDL the project uses")

set_target_properties(hil_dronecan PROPERTIES EXPORT_NAME dronecan)
set_target_properties(hil_build_info PROPERTIES EXPORT_NAME build_info)
install(TARGETS hil_dronecan hil_build_info EXPORT hilTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../dsdl/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hil/dsdl)
