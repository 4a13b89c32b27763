# Tests of the hil CLI through its real interface.
add_test(NAME harness.cli_lists_verbs COMMAND hil --help)
set_tests_properties(harness.cli_lists_verbs PROPERTIES PASS_REGULAR_EXPRESSION "bench1d" LABELS "harness;cli")
add_test(NAME harness.cli_unknown_verb_exits_2 COMMAND sh -c "$<TARGET_FILE:hil> no-such-verb; test $? -eq 2")
set_tests_properties(harness.cli_unknown_verb_exits_2 PROPERTIES LABELS "harness;cli")
add_subdirectory(bench1d)
