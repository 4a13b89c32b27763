# Tests mirror the source folders. GoogleTest suites are registered with ctest through
# gtest_discover_tests; benchmarks are built here but run by `./hil bench` (never timed in tests).
if(HIL_FUZZ)
  # The fuzz tree (clang, -fsanitize=fuzzer) builds only fuzz targets.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
    add_subdirectory(fuzz)
  endif()
  return()
endif()
if(CMAKE_CROSSCOMPILING)
  # A cross tree (build/arm64) builds only the helper programs the arm64 tier runs under qemu-user.
  add_subdirectory(arm64)
  return()
endif()

find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# hil_add_gtest(<name> SOURCES ... LIBS ...): one test binary, its tests discovered into ctest.
function(hil_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  hil_project_target(${name})
  # A GTEST_SKIP shows as skipped in ctest, not as passed (./hil test fails on a skip under HIL_CI=1).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  # The labels are set by a script ctest reads after the discovered list (gtest_discover_tests's own
  # PROPERTIES would keep only the first label of a list).
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file} "foreach(t IN LISTS ${name}_TESTS)\n  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${ARG_LABELS};unit\")\nendforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

add_subdirectory(docs)
add_subdirectory(bus)
add_subdirectory(vm)
add_subdirectory(controller)
if(NOT HIL_CONTROLLER_ONLY)
  add_subdirectory(plant)
  add_subdirectory(harness)
  add_subdirectory(arm64)
  add_subdirectory(vehicle)
  add_subdirectory(board)
  add_subdirectory(install)
endif()
