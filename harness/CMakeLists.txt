# The hil CLI. Depends on bus/, controller/ and plant/ (never the other way round).

# hil_plot: gnuplot as a child process for paper-style PNGs (bench1d now, run reports later).
add_library(hil_plot STATIC src/plot.cpp)
target_include_directories(hil_plot PUBLIC src)
hil_project_target(hil_plot)
# hil_bench1d: the paper's Section III benchmark on the controller library's virtual-mass code.
add_library(hil_bench1d STATIC src/bench1d/bench1d.cpp)
target_include_directories(hil_bench1d PUBLIC src)
target_link_libraries(hil_bench1d PUBLIC hil_control)
hil_project_target(hil_bench1d)

# hil_harness_core: scenarios, expectations, recording, judging, reports (everything the verbs share).
add_library(hil_harness_core STATIC
  src/yaml_reader.cpp
  src/series.cpp
  src/scenario.cpp
  src/process.cpp
  src/recorder.cpp
  src/run.cpp
  src/run_stages.cpp
  src/bus_accounting.cpp
  src/bus_schedule.cpp
  src/evaluate.cpp
  src/fault_metrics.cpp
  src/metrics.cpp
  src/scenario_keys.cpp
  src/report.cpp
  src/text_file.cpp
  src/vehicle/preflight.cpp
  src/vehicle/gcs.cpp
  src/vehicle/controller_link.cpp
  src/external.cpp
  src/judge.cpp
)
target_include_directories(hil_harness_core PUBLIC src)
target_link_libraries(hil_harness_core PUBLIC hil_plot hil_bus hil_dronecan hil_input hil_plant_world hil_plant_node hil_plant_faults hil_control_params hil_controller_node hil_cli hil_json yaml-cpp spdlog::spdlog)
hil_project_target(hil_harness_core)

# hil_sweep: sweep files, their expansion into runs, shards, parallel runs, merged reports.
add_library(hil_sweep STATIC
  src/sweep/yaml_tree.cpp
  src/sweep/checks.cpp
  src/sweep/sweep_file.cpp
  src/sweep/expand.cpp
  src/sweep/shard.cpp
  src/sweep/metadata.cpp
  src/sweep/summary.cpp
  src/sweep/runner.cpp
  src/sweep/command.cpp
  src/sweep/bundle.cpp
  src/sweep/slurm.cpp
  src/sweep/submit.cpp
)
target_include_directories(hil_sweep PUBLIC src)
target_link_libraries(hil_sweep PUBLIC hil_harness_core hil_plant_model PRIVATE hil_json)
hil_project_target(hil_sweep)

# hil_stack_bench: `hil bench`, the whole stack's speed (runs `hil run`, replays physics in-process).
add_library(hil_stack_bench STATIC src/bench/replay.cpp src/bench/round_trip.cpp src/bench/stack_bench.cpp)
target_include_directories(hil_stack_bench PUBLIC src)
target_link_libraries(hil_stack_bench PUBLIC hil_harness_core hil_plant_world hil_dronecan PRIVATE hil_json)
hil_project_target(hil_stack_bench)

add_executable(hil
  src/main.cpp
  src/verbs.cpp
  src/verb_run.cpp
  src/verb_check.cpp
  src/verb_sweep.cpp
  src/verb_report.cpp
  src/verb_bench1d.cpp
  src/verb_decode.cpp
  src/verb_bus_load.cpp
  src/verb_bench.cpp
  src/verb_gcs.cpp
  src/verb_preflight.cpp
  src/verb_params.cpp
  src/verb_judge.cpp
)
target_include_directories(hil PRIVATE src)
target_link_libraries(hil PRIVATE hil_harness_core hil_sweep hil_stack_bench hil_bus hil_dronecan hil_bench1d hil_plot hil_cli hil_json CLI11::CLI11 spdlog::spdlog)
hil_project_target(hil)
add_dependencies(hil_apps hil)
install(TARGETS hil RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
