# plant/: the pure Simbody model library and the hil-plant binary. Depends on bus/ only.
#
# hil_plant_model: the world model (rigid body, rotors, walls, pushes, sensors, ESCs). No I/O.
# hil_plant_world: the YAML world-file loader that fills hil::plant::World (the only file I/O).

# Simbody 3.7's headers do not compile as C++20 (its index types' operator== becomes ambiguous under
# the C++20 rewritten-comparison rules), so the one translation unit that includes them is built as
# C++17. Its header (src/simbody_body.hpp) exposes Eigen types only; nothing else sees Simbody.
add_library(hil_plant_simbody OBJECT src/simbody_body.cpp)
set_target_properties(hil_plant_simbody PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
# Debian's Simbody is built without NDEBUG, and some of its classes (SimTK::CacheEntryInfo in
# StateImpl.h) have debug-only members: including its headers with NDEBUG defined gives them another
# layout than the library's (an ODR violation that crashes in realizeTopology). So this one unit is
# compiled with NDEBUG undefined (-U comes after the build type's -DNDEBUG on the command line).
target_compile_options(hil_plant_simbody PRIVATE -UNDEBUG)
target_include_directories(hil_plant_simbody SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(hil_plant_simbody PRIVATE Eigen3::Eigen)
hil_project_target(hil_plant_simbody)

add_library(hil_plant_model STATIC
  src/world.cpp
  src/world_keys.cpp
  src/noise.cpp
  src/model.cpp
  src/sensors.cpp
  src/esc.cpp
  src/plant.cpp
  $<TARGET_OBJECTS:hil_plant_simbody>
)
target_include_directories(hil_plant_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_plant_model PUBLIC Eigen3::Eigen hil_preset PRIVATE ${Simbody_LIBRARIES} hil_input)
hil_project_target(hil_plant_model)

add_library(hil_plant_world STATIC src/world_file.cpp)
target_link_libraries(hil_plant_world PUBLIC hil_plant_model PRIVATE hil_input yaml-cpp)
hil_project_target(hil_plant_world)

set_target_properties(hil_plant_model PROPERTIES EXPORT_NAME plant_model)
set_target_properties(hil_plant_world PROPERTIES EXPORT_NAME plant_world)
install(TARGETS hil_plant_model hil_plant_world EXPORT hilTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY worlds/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hil/worlds)

# hil_plant_node: the hil-plant binary's shell as small testable units (app/): the command line and
# run configuration, the emulated DroneCAN nodes, the scripted ground station, the lockstep /
# real-time loop, the telemetry writer and the JSON report. app/main.cpp only parses and installs
# the signal handlers.
# hil_plant_faults: the fault schedule's schema and parser (app/include/hil/plant_app/fault_spec.hpp),
# shared with the harness, which checks a scenario's faults with it.
add_library(hil_plant_faults STATIC app/src/fault_spec.cpp)
target_include_directories(hil_plant_faults PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/app/include>)
target_link_libraries(hil_plant_faults PRIVATE hil_input yaml-cpp)
hil_project_target(hil_plant_faults)

add_library(hil_plant_node STATIC
  app/src/faults.cpp
  app/src/options.cpp
  app/src/ground_station.cpp
  app/src/nodes.cpp
  app/src/telemetry.cpp
  app/src/loop.cpp
  app/src/report.cpp
  app/src/app.cpp
)
target_include_directories(hil_plant_node PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/app/include>)
target_link_libraries(hil_plant_node PUBLIC hil_plant_world hil_plant_faults hil_dronecan hil_cli hil_json PRIVATE hil_input CLI11::CLI11
  spdlog::spdlog)
hil_project_target(hil_plant_node)

add_executable(hil-plant app/main.cpp)
target_link_libraries(hil-plant PRIVATE hil_plant_node hil_cli spdlog::spdlog)
hil_project_target(hil-plant)
add_dependencies(hil_apps hil-plant)
install(TARGETS hil-plant RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
