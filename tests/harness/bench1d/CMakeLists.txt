# Tests of the 1-D benchmark (hil bench1d): the model against closed forms, and the CLI end to end.
hil_add_gtest(test_bench1d SOURCES test_bench1d.cpp LIBS hil_bench1d hil_plot LABELS harness)

set(_out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
add_test(NAME harness.bench1d_cli_writes_its_files
  COMMAND sh -c "rm -rf '${_out}' && '$<TARGET_FILE:hil>' bench1d --out '${_out}' --duration 3 && \
for f in fig3.png fig4.png summary.csv fig3_kv_ratio_0.5.csv fig3_kv_ratio_1.csv fig3_kv_ratio_2.csv \
fig4_mv_ratio_0.1.csv fig4_mv_ratio_1.csv fig4_mv_ratio_10.csv; do test -s '${_out}'/$f || { echo missing $f; exit 1; }; done && \
head -c 8 '${_out}/fig3.png' | od -An -c | grep -q 'P   N   G'")
set_tests_properties(harness.bench1d_cli_writes_its_files PROPERTIES LABELS "harness;cli")
set(_bad ${CMAKE_CURRENT_BINARY_DIR}/cli_bad)
add_test(NAME harness.bench1d_cli_bad_option_exits_2_and_writes_nothing
  COMMAND sh -c "rm -rf '${_bad}'; '$<TARGET_FILE:hil>' bench1d --out '${_bad}' --m-r -1; rc=$?; test $rc -eq 2 && test ! -e '${_bad}' && \
'$<TARGET_FILE:hil>' bench1d --out '${_bad}' --no-such-option; test $? -eq 2 && test ! -e '${_bad}' && \
'$<TARGET_FILE:hil>' bench1d --out '${_bad}' --coupling quadrotor --d-v2 0.1; test $? -eq 2 && test ! -e '${_bad}'")
set_tests_properties(harness.bench1d_cli_bad_option_exits_2_and_writes_nothing PROPERTIES LABELS "harness;cli")

add_executable(bench_bench1d bench_bench1d.cpp)
target_link_libraries(bench_bench1d PRIVATE hil_bench1d benchmark::benchmark)
hil_project_target(bench_bench1d)
