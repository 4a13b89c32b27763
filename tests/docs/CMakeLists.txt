# The documentation's links (label docs; well under a second): every relative link of README.md and
# docs/*.md resolves to a file and heading that exist, and README.md stays within 300 lines
# (docs_check_links, check_links.cpp). The self-test runs the checker on a broken copy (fixture/) and
# requires exit 1 with exactly the problems listed in fixture.expected (its docs/pending.md is a
# pending page, --pending, so that the link to it passes while it does not exist).
add_executable(docs_check_links check_links.cpp)
hil_project_target(docs_check_links)

add_test(NAME docs.links COMMAND docs_check_links ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.links PROPERTIES LABELS docs TIMEOUT 30)

add_test(NAME docs.links_selftest
         COMMAND sh -c "\"$1\" \"$2\" --max-readme-lines 5 --pending docs/pending.md > \"$3\"; rc=$?; diff \"$4\" \"$3\" && test $rc -eq 1"
                 sh $<TARGET_FILE:docs_check_links> ${CMAKE_CURRENT_SOURCE_DIR}/fixture
                 ${CMAKE_CURRENT_BINARY_DIR}/selftest.out ${CMAKE_CURRENT_SOURCE_DIR}/fixture.expected)
set_tests_properties(docs.links_selftest PROPERTIES LABELS docs TIMEOUT 30)

# The generated reference tables (docs/reference.md: the controller's parameters, the project's DSDL)
# must match the code: docs_reference regenerates them and compares (reference.cpp).
add_executable(docs_reference reference.cpp)
target_link_libraries(docs_reference PRIVATE hil_control hil_dronecan hil_harness_core)
hil_project_target(docs_reference)
add_test(NAME docs.reference COMMAND docs_reference ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.reference PROPERTIES LABELS docs TIMEOUT 30)
