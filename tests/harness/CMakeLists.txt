# Tests of the hil CLI and the harness core.
add_test(NAME harness.cli_lists_verbs COMMAND hil --help)
set_tests_properties(harness.cli_lists_verbs PROPERTIES PASS_REGULAR_EXPRESSION "bench1d" LABELS "harness;cli")
add_test(NAME harness.cli_unknown_verb_exits_2 COMMAND sh -c "$<TARGET_FILE:hil> no-such-verb; test $? -eq 2")
set_tests_properties(harness.cli_unknown_verb_exits_2 PROPERTIES LABELS "harness;cli")

hil_add_gtest(test_harness_core SOURCES test_harness_core.cpp LIBS hil_harness_core LABELS harness)
# The metric registry: registered once, computable, and nothing computed outside it (the test reads
# the computations' sources).
hil_add_gtest(test_metrics SOURCES test_metrics.cpp LIBS hil_harness_core LABELS harness)
target_compile_definitions(test_metrics PRIVATE HIL_HARNESS_SRC_DIR="${CMAKE_SOURCE_DIR}/harness/src")
hil_add_gtest(test_text_file SOURCES test_text_file.cpp LIBS hil_harness_core LABELS harness)
hil_add_gtest(test_bad_input SOURCES test_bad_input.cpp LIBS hil_harness_core LABELS "harness;scenario-errors")
hil_add_gtest(test_bus_accounting SOURCES test_bus_accounting.cpp LIBS hil_harness_core LABELS harness)
# Facts shared across the bus (the vehicle preset, the failsafe codes), checked everywhere they are used.
hil_add_gtest(test_shared_facts SOURCES test_shared_facts.cpp LIBS hil_harness_core LABELS harness)
target_compile_definitions(test_shared_facts PRIVATE HIL_DSDL_DIR="${HIL_DSDL_DIR}")
hil_add_gtest(test_plot SOURCES test_plot.cpp LIBS hil_plot LABELS harness)
# The external controller's scenario rules and hil judge (no controller process; tests/board has those).
hil_add_gtest(test_board_harness SOURCES test_board_harness.cpp LIBS hil_harness_core LABELS "harness;board")

# The broken-scenario corpus: each file is refused with its announced message, exit 2, nothing started.
file(GLOB HIL_BROKEN_SCENARIOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/broken/*.yaml)
foreach(f ${HIL_BROKEN_SCENARIOS})
  get_filename_component(n ${f} NAME_WE)
  add_test(NAME harness.broken.${n}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_broken.sh $<TARGET_FILE:hil> ${f}
                   ${CMAKE_CURRENT_BINARY_DIR}/broken-runs/${n})
  set_tests_properties(harness.broken.${n} PROPERTIES LABELS "harness;scenario-errors")
endforeach()

add_subdirectory(bench1d)
add_subdirectory(sweep)

# Every scenario passes in lockstep (sweep files, which name a base scenario, are run by their own tests).
file(GLOB HIL_SCENARIOS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenarios/*.yaml ${CMAKE_SOURCE_DIR}/scenarios/faults/*.yaml)
foreach(f ${HIL_SCENARIOS})
  file(STRINGS ${f} is_sweep REGEX "^sweep:")
  if(is_sweep)
    continue()
  endif()
  get_filename_component(n ${f} NAME_WE)
  add_test(NAME harness.scenario.${n} COMMAND hil run ${f} --out ${CMAKE_CURRENT_BINARY_DIR}/scenario-runs/${n})
  set_tests_properties(harness.scenario.${n} PROPERTIES LABELS "harness;scenario" TIMEOUT 600
                       FIXTURES_SETUP scenario_runs)
  list(APPEND HIL_SCENARIO_NAMES ${n})
  file(STRINGS ${f} is_realtime REGEX "^mode: realtime")
  if(is_realtime)
    # Real time is judged against the wall clock: keep the other tests off the cores meanwhile. The
    # highest COST runs it first, alone, instead of waiting for a long VM tier to end.
    set_tests_properties(harness.scenario.${n} PROPERTIES RUN_SERIAL TRUE COST 1000)
  endif()
endforeach()

# Every scenario's outputs as the digests in golden/outputs.txt say: a change that moves an output
# fails here, and its message tells how to regenerate the file when the move is meant.
add_test(NAME harness.golden_outputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/golden_outputs.py ${CMAKE_CURRENT_SOURCE_DIR}/golden/outputs.txt
                 ${CMAKE_CURRENT_BINARY_DIR}/scenario-runs ${HIL_SCENARIO_NAMES})
set_tests_properties(harness.golden_outputs PROPERTIES LABELS "harness;scenario" FIXTURES_REQUIRED scenario_runs)

# Same scenario and seed => byte-identical bus log; another seed => another log, same verdicts.
add_test(NAME harness.determinism_fig8
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/determinism.sh $<TARGET_FILE:hil>
                 ${CMAKE_SOURCE_DIR}/scenarios/fig8_wall_contact.yaml ${CMAKE_CURRENT_BINARY_DIR}/determinism)
set_tests_properties(harness.determinism_fig8 PROPERTIES LABELS "harness;scenario" TIMEOUT 600)

# The lockstep busy-wait and the per-process extra arguments reach both processes; results do not move.
add_test(NAME harness.run_options
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_options.sh $<TARGET_FILE:hil> ${CMAKE_SOURCE_DIR}/scenarios/hover.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/run-options)
set_tests_properties(harness.run_options PROPERTIES LABELS "harness;cli" TIMEOUT 300)

# Supervision: a crash or a hang of either process ends the run with its reason and a complete log.
file(GLOB HIL_SUPERVISION CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/supervision/*.yaml)
foreach(f ${HIL_SUPERVISION})
  get_filename_component(n ${f} NAME_WE)
  add_test(NAME harness.supervision.${n}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_outcome.sh $<TARGET_FILE:hil> ${f}
                   ${CMAKE_CURRENT_BINARY_DIR}/supervision-runs/${n})
  set_tests_properties(harness.supervision.${n} PROPERTIES LABELS "harness;supervision" TIMEOUT 120)
endforeach()

# A frame lost in lockstep (a real bus's loss, injected with the fault action `lose`): resent, the
# same flight as without the loss, "record complete" fails.
add_test(NAME harness.lockstep_loss
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_loss.sh $<TARGET_FILE:hil>
                 ${CMAKE_CURRENT_SOURCE_DIR}/loss/lockstep_loss.yaml ${CMAKE_CURRENT_BINARY_DIR}/lockstep-loss)
set_tests_properties(harness.lockstep_loss PROPERTIES LABELS "harness;faults" TIMEOUT 300)

# SIGINT to a running `hil run` (real time, interrupted once its frames span 2 s): both children stop,
# the partial result and logs are written, exit 130.
add_test(NAME harness.sigint
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sigint.sh $<TARGET_FILE:hil> ${CMAKE_SOURCE_DIR}/scenarios/hover.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/sigint-run)
set_tests_properties(harness.sigint PROPERTIES LABELS "harness;faults" TIMEOUT 120)

# fig8 and fig9 over SocketCAN vcan0/vcan1: in the VM tier where the host has no CAN (one boot for both).
add_test(NAME vm_scenarios_vcan
         COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/socketcan-tier.sh --command --
                 ${CMAKE_CURRENT_SOURCE_DIR}/vcan_scenarios.sh $<TARGET_FILE:hil>
                 ${CMAKE_SOURCE_DIR}/scenarios/fig8_wall_contact.yaml ${CMAKE_SOURCE_DIR}/scenarios/fig9_human_push.yaml)
set_tests_properties(vm_scenarios_vcan PROPERTIES
  LABELS "vm;socketcan;harness" SKIP_RETURN_CODE 77 RESOURCE_LOCK vcan TIMEOUT 1200 COST 80)

# hil bench on a short scenario, twice: exits 0 only if both runs complete, give the same bus.log,
# and the physics-only replay of each run's recorded commands reproduces its final state exactly
# (the physics-only figure is measured on the same trajectory as the stack).
add_test(NAME harness.bench_replay
         COMMAND hil bench ${CMAKE_SOURCE_DIR}/scenarios/hover.yaml --runs 2 --realtime-s 0 -q
                 --out ${CMAKE_CURRENT_BINARY_DIR}/bench-replay)
set_tests_properties(harness.bench_replay PROPERTIES LABELS "harness;bench" TIMEOUT 300)

# bus.log read by the can-utils tools (log2asc, log2long) and python-can agrees with hil decode on
# every frame and time (log_interop.py; a 2 s lockstep run). Missing tools: skip, a failure in CI.
add_test(NAME harness.log_interop
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/log_interop.py $<TARGET_FILE:hil>
                 ${CMAKE_CURRENT_SOURCE_DIR}/interop_hover.yaml ${CMAKE_CURRENT_BINARY_DIR}/interop-run)
set_tests_properties(harness.log_interop PROPERTIES LABELS "harness;cli;interop" SKIP_RETURN_CODE 77 TIMEOUT 120)

# The command-line conventions on every verb and both process binaries: exit codes (0 pass or
# --help, 1 a failed expectation, 2 bad usage), --version with the commit, -q/-v, "did you mean" for
# a mistyped verb or option, defaults in --help.
add_test(NAME harness.cli_exit_codes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_exit_codes.sh $<TARGET_FILE:hil> $<TARGET_FILE:hil-plant>
                 $<TARGET_FILE:hil-controller> ${CMAKE_CURRENT_BINARY_DIR}/cli-exit-codes)
set_tests_properties(harness.cli_exit_codes PROPERTIES LABELS "harness;cli" TIMEOUT 60)

# hil check --explain KEY: the entry of docs/reference.md for one key or metric.
add_test(NAME harness.check_explain
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_explain.sh $<TARGET_FILE:hil> ${CMAKE_SOURCE_DIR}/docs/reference.md)
set_tests_properties(harness.check_explain PROPERTIES LABELS "harness;cli;docs" TIMEOUT 60)

# No simbus segment outlives its processes: SIGKILL of each process of a run, named buses, hil gcs.
add_test(NAME harness.simbus_leftovers
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/simbus_leftovers.sh $<TARGET_FILE:hil> ${CMAKE_SOURCE_DIR}/scenarios/hover.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/simbus-leftovers)
# Serial (it counts the segments in /dev/shm) and first (COST), before the VM tiers start.
set_tests_properties(harness.simbus_leftovers PROPERTIES LABELS "harness;faults;simbus" TIMEOUT 300 RUN_SERIAL TRUE COST 1000)

# Bad input through the command lines: size limits under a memory cap, FIFOs and devices, seeds,
# CAN FD logs, writes beside the run folder, physics that diverges inside the documented ranges.
add_test(NAME harness.bad_input
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh $<TARGET_FILE:hil> $<TARGET_FILE:hil-plant>
                 ${CMAKE_CURRENT_BINARY_DIR}/bad-input)
set_tests_properties(harness.bad_input PROPERTIES LABELS "harness;scenario-errors" TIMEOUT 300)
if(HIL_SANITIZE)
  # ASan reserves terabytes of address space: the memory cap (prlimit --as) is left out there; the
  # size limits still refuse the same inputs with exit 2 (bad_input.sh).
  set_tests_properties(harness.bad_input PROPERTIES ENVIRONMENT HIL_SANITIZED=1)
endif()
