# Tests of hil sweep and hil report: the library (expansion, errors, shards, checks, the report's
# order independence), and the CLI end to end (parallel isolation, sharded = unsharded report, the
# paper's Figures 3 and 4 on the quadrotor).
hil_add_gtest(test_sweep SOURCES test_sweep.cpp LIBS hil_sweep LABELS harness)
# The pieces of hil sweep --submit slurm: the bundle, the job scripts (run by sh), Slurm's outputs.
hil_add_gtest(test_slurm SOURCES test_slurm.cpp LIBS hil_sweep LABELS harness)

set(_here ${CMAKE_CURRENT_SOURCE_DIR})
set(_out ${CMAKE_CURRENT_BINARY_DIR})

# The CLI: dry runs, shards (K/N and auto), bad input exits 2 and writes nothing.
add_test(NAME harness.sweep.cli COMMAND ${_here}/cli.sh $<TARGET_FILE:hil> ${_here} ${_out}/cli)
set_tests_properties(harness.sweep.cli PROPERTIES LABELS "harness;sweep" TIMEOUT 120)
# hil sweep --submit slurm against stand-ins for sbatch, squeue and scancel (no cluster needed).
add_test(NAME harness.sweep.submit_cli COMMAND ${_here}/submit_cli.sh $<TARGET_FILE:hil> ${_here} ${_out}/submit_cli)
set_tests_properties(harness.sweep.submit_cli PROPERTIES LABELS "harness;sweep" TIMEOUT 180)
# The Kubernetes, GitHub Actions and GitLab snippets of docs/sweeps.md, run as written (dry runs).
add_test(NAME harness.sweep.docs_snippets
         COMMAND ${_here}/docs_snippets.sh $<TARGET_FILE:hil> ${CMAKE_SOURCE_DIR} ${_out}/docs_snippets)
set_tests_properties(harness.sweep.docs_snippets PROPERTIES LABELS "harness;sweep;docs" TIMEOUT 120)

# The tests below run several lockstep runs at once (--jobs 2 or more on a 2-core machine). Other
# tests may run beside them: in lockstep the recorder holds the senders of its bus, so a loaded
# machine slows a run down and changes nothing in it. COST starts the long ones early (ctest runs
# tests in descending cost; a fresh clone has no measured costs), so they do not trail at the end.
add_test(NAME harness.sweep.parallel_runs_are_isolated
         COMMAND ${_here}/parallel_isolation.sh $<TARGET_FILE:hil> ${_here}/parallel_fig8.yaml ${_out}/parallel)
set_tests_properties(harness.sweep.parallel_runs_are_isolated PROPERTIES LABELS "harness;sweep" TIMEOUT 600)

add_test(NAME harness.sweep.sharded_report_equals_unsharded
         COMMAND ${_here}/shard_report.sh $<TARGET_FILE:hil> ${_here}/small_hover.yaml ${_out}/shards)
set_tests_properties(harness.sweep.sharded_report_equals_unsharded PROPERTIES LABELS "harness;sweep" TIMEOUT 600 COST 10)

# The paper's Figures 3 and 4 on the quadrotor: every run and every sweep check passes.
# Their folders are also the local sweeps the Slurm tier compares its merged reports with (fixtures).
foreach(fig fig3_stiffness_ratio fig4_mass_ratio)
  add_test(NAME harness.sweep.${fig}
           COMMAND sh -c "rm -rf '${_out}/${fig}' && '$<TARGET_FILE:hil>' sweep '${CMAKE_SOURCE_DIR}/scenarios/${fig}.yaml' --out '${_out}/${fig}' --jobs 2")
  set_tests_properties(harness.sweep.${fig} PROPERTIES LABELS "harness;sweep;scenario" TIMEOUT 600 COST 8
                       FIXTURES_SETUP sweep_${fig})
endforeach()

# Control fidelity over the operating envelope (scenarios/fidelity/, docs/controller.md "Fidelity"):
# the CI subsets of the contact and push sweeps, every run and every cross-run check against the
# closed forms. The full grids are the longer tier, run by hand. Label fidelity: the sanitizer pass
# of CI leaves them out (.ci/run): they run the same harness, plant and controller code as the
# scenario tests, which it does run, 65 times over, and judge numbers the sanitizers do not change.
foreach(fid contact_ci push_ci)
  add_test(NAME harness.sweep.fidelity_${fid}
           COMMAND sh -c "rm -rf '${_out}/fidelity_${fid}' && '$<TARGET_FILE:hil>' sweep '${CMAKE_SOURCE_DIR}/scenarios/fidelity/${fid}.yaml' --out '${_out}/fidelity_${fid}' --jobs 2")
  set_tests_properties(harness.sweep.fidelity_${fid} PROPERTIES LABELS "harness;sweep;scenario;fidelity" TIMEOUT 900 COST 60)
endforeach()

# The Slurm tier: a one-node cluster in a scratch folder, fig3 and fig4 as job arrays whose merged
# reports equal the local sweeps above, failed and cancelled shards, sbatch refusing
# (slurm_tier.sh). Not in the sanitizer build: it tests the meeting with Slurm, and the sanitized
# suite runs the same sweeps locally (and the submission through stand-ins, submit_cli.sh).
if(NOT HIL_SANITIZE)
  add_test(NAME harness.sweep.slurm
           COMMAND ${_here}/slurm_tier.sh $<TARGET_FILE:hil> ${_here} ${_out}/slurm
                   ${_out}/fig3_stiffness_ratio ${_out}/fig4_mass_ratio)
  set_tests_properties(harness.sweep.slurm PROPERTIES LABELS "slurm;harness;sweep" TIMEOUT 900 COST 45
                       SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED "sweep_fig3_stiffness_ratio;sweep_fig4_mass_ratio")
endif()

# Sweep throughput against --jobs (./hil bench Sweep); not a ctest test.
add_executable(bench_sweep bench_sweep.cpp)
target_link_libraries(bench_sweep PRIVATE hil_sweep benchmark::benchmark)
target_compile_definitions(bench_sweep PRIVATE HIL_EXE="$<TARGET_FILE:hil>"
                           HIL_BENCH_SWEEP="${CMAKE_CURRENT_SOURCE_DIR}/bench_sweep.yaml"
                           HIL_BENCH_OUT="${CMAKE_CURRENT_BINARY_DIR}/bench")
add_dependencies(bench_sweep hil)
hil_project_target(bench_sweep)
