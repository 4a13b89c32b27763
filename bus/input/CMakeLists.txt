# hil_input: how every binary reads its input files. Bounded reads of regular files (a FIFO, a device,
# a file over its size limit is refused with a message, never read), strict numbers (decimal only,
# in range), YAML loaded as one document with file:line:column errors, and the nearest known name
# for "did you mean". Used by the scenario,
# world, parameter, fault, sweep and push-CSV loaders of all three binaries; depends on nothing of
# the project (docs/bad-input.md lists every limit).
add_library(hil_input STATIC
  src/input_file.cpp
  src/nearest_name.cpp
  src/numbers.cpp
  src/yaml_document.cpp
)
target_include_directories(hil_input PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_input PUBLIC yaml-cpp)
hil_project_target(hil_input)

# Exported: the exported loaders (plant_world, control_params) link it.
set_target_properties(hil_input PROPERTIES EXPORT_NAME input)
install(TARGETS hil_input EXPORT hilTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
