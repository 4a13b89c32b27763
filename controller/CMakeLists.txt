# controller/: the pure control library (no I/O, no clock) and the hil-controller binary.
# Depends on bus/ only.
#
# hil_control: the cascade (estimator, virtual mass, impedance, thrust/attitude map, attitude
# control, mixer, force observer and limit, failsafes, VehicleController) and the parameter table.
# No I/O, no clock, no allocation per step; Eigen only.
add_library(hil_control STATIC
  src/attitude_control.cpp
  src/authority.cpp
  src/estimator.cpp
  src/failsafe.cpp
  src/force_observer.cpp
  src/impedance.cpp
  src/mixer.cpp
  src/node_check.cpp
  src/params.cpp
  src/thrust_attitude.cpp
  src/vehicle_controller.cpp
  src/virtual_mass.cpp
)
target_include_directories(hil_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hil_control PUBLIC Eigen3::Eigen hil_preset hil_failsafe_codes)
hil_project_target(hil_control)

# hil_control_params: the YAML loader of the parameter table (yaml-cpp), kept apart so that the pure
# library has no YAML dependency.
add_library(hil_control_params STATIC src/params_yaml.cpp)
target_link_libraries(hil_control_params PUBLIC hil_control PRIVATE hil_input yaml-cpp)
hil_project_target(hil_control_params)

set_target_properties(hil_control PROPERTIES EXPORT_NAME control)
set_target_properties(hil_control_params PROPERTIES EXPORT_NAME control_params)
install(TARGETS hil_control hil_control_params EXPORT hilTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES params/pelican.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/hil/params)

# hil_controller_node: the hil-controller binary without main() (controller/app/): the DroneCAN
# node and its conversions (no I/O, no clock; what the in-process tests and benchmarks run), the
# event loop, the command line and the exit report.
add_library(hil_controller_node STATIC
  app/src/cli.cpp
  app/src/convert.cpp
  app/src/node.cpp
  app/src/realtime.cpp
  app/src/report.cpp
  app/src/run.cpp
  app/src/services.cpp
)
target_include_directories(hil_controller_node PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/app/include>)
target_link_libraries(hil_controller_node PUBLIC hil_control hil_dronecan hil_control_params
  PRIVATE hil_input hil_cli hil_json spdlog::spdlog CLI11::CLI11)
hil_project_target(hil_controller_node)

add_executable(hil-controller app/main.cpp)
target_link_libraries(hil-controller PRIVATE hil_controller_node)
hil_project_target(hil-controller)
add_dependencies(hil_apps hil-controller)
install(TARGETS hil-controller RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The systemd unit for the vehicle (controller/deploy/): written at install time, so that its paths
# are those of the prefix it is installed into (`cmake --install build --prefix DIR` included), not
# of the prefix the tree was configured with. DESTDIR is honoured (a staged install keeps the final
# paths inside the unit).
install(CODE "
  set(HIL_UNIT_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(HIL_UNIT_DATADIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/deploy/hil-controller.service.in\"
                 \"${CMAKE_CURRENT_BINARY_DIR}/unit/hil-controller.service\" @ONLY)
  file(INSTALL \"${CMAKE_CURRENT_BINARY_DIR}/unit/hil-controller.service\"
       DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
")
