# Unit tests of controller/ (one suite per stage), the closed loop on a rigid body written in the
# test, the failsafe table, the parameter loader; bench_controller (not in ctest).
hil_add_gtest(test_control_stages
  SOURCES test_thrust_attitude.cpp test_mixer.cpp test_virtual_mass.cpp test_force_observer.cpp test_estimator.cpp
          test_attitude_integral.cpp
  LIBS hil_control LABELS controller)
hil_add_gtest(test_control_loop
  SOURCES test_closed_loop.cpp test_failsafe.cpp test_retune.cpp
  LIBS hil_control LABELS controller)
# The required-node rule shared with `hil preflight`, and the controller's arming on it.
hil_add_gtest(test_control_node_check SOURCES test_node_check.cpp LIBS hil_control LABELS controller)
hil_add_gtest(test_control_params SOURCES test_params.cpp test_authority.cpp test_param_defaults.cpp LIBS hil_control_params LABELS controller)
target_compile_definitions(test_control_params PRIVATE HIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_controller bench_controller.cpp)
target_link_libraries(bench_controller PRIVATE hil_control benchmark::benchmark)
hil_project_target(bench_controller)

# Replaces operator new for its whole binary: kept apart from the other suites.
hil_add_gtest(test_control_no_alloc SOURCES test_no_alloc.cpp LIBS hil_control LABELS controller)

# hil-controller through the bus: the built binary on a private simbus against a test node.
hil_add_gtest(test_controller_bus SOURCES test_controller_bus.cpp
  LIBS hil_dronecan hil_control_params hil_json LABELS "controller;integration")
target_compile_definitions(test_controller_bus PRIVATE HIL_CONTROLLER_BIN="$<TARGET_FILE:hil-controller>"
  HIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_controller_bus hil-controller)

# The interaction command's contact-force limit in the library (the operator's bound).
hil_add_gtest(test_control_force_limit_command SOURCES test_force_limit_command.cpp LIBS hil_control LABELS controller)

# hil_controller_node in process: conversions and the node's rules.
hil_add_gtest(test_controller_node SOURCES test_controller_node.cpp LIBS hil_controller_node LABELS controller)
# The configuration services (GetSet, ExecuteOpcode, RestartNode, Session) in process.
hil_add_gtest(test_controller_services SOURCES test_controller_services.cpp LIBS hil_controller_node
  LABELS "controller;board")
# Replaces operator new for its whole binary: the node's per-frame path allocates nothing.
hil_add_gtest(test_controller_node_no_alloc SOURCES test_controller_node_no_alloc.cpp
  LIBS hil_controller_node LABELS controller)

# Frame in -> frame out through the node (in process) and through the binary on simbus, next to the
# bare simbus round trip (not in ctest; `./hil bench ControllerNode|RoundTrip`).
add_executable(bench_controller_node bench_controller_node.cpp)
target_link_libraries(bench_controller_node PRIVATE hil_controller_node benchmark::benchmark)
target_compile_definitions(bench_controller_node PRIVATE HIL_CONTROLLER_BIN="$<TARGET_FILE:hil-controller>"
  HIL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
hil_project_target(bench_controller_node)
add_dependencies(bench_controller_node hil-controller)

# hil-controller's whole per-sample loop (bus receive, ControllerNode::on_frame, send) allocates
# nothing after start-up; replaces operator new for its binary.
hil_add_gtest(test_controller_loop_no_alloc SOURCES test_controller_loop_no_alloc.cpp
  LIBS hil_controller_node LABELS "controller;faults")
