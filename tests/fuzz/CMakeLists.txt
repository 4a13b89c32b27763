# The fuzz tier: libFuzzer targets, built only in the fuzz tree (`./hil test` configures build/fuzz
# with clang and -DHIL_FUZZ=ON and builds the custom target `hil_fuzzers`; `./hil fuzz NAME --time S`
# runs one target). Every target gets a ctest test that runs it for a bounded time on a scratch copy
# of its seed corpus (tests/fuzz/corpus/<name>/, small, checked in): the checkout is never written.
#
# To add a target:  hil_add_fuzzer(<name> SOURCES fuzz_<name>.cpp LIBS <libraries> [SECONDS s])
# It builds fuzz_<name>; the libraries it links are instrumented for coverage and sanitizers too.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HIL_FUZZ=ON needs clang: configure with CC=clang CXX=clang++")
endif()

add_custom_target(hil_fuzzers)
set(HIL_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# Instruments a library target (once) so libFuzzer sees its coverage and ASan/UBSan check its code.
function(hil_fuzz_instrument lib)
  get_target_property(done ${lib} HIL_FUZZ_INSTRUMENTED)
  if(done)
    return()
  endif()
  set_property(TARGET ${lib} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link ${HIL_FUZZ_FLAGS})
  set_property(TARGET ${lib} PROPERTY HIL_FUZZ_INSTRUMENTED TRUE)
  get_target_property(deps ${lib} LINK_LIBRARIES)
  foreach(dep IN LISTS deps)
    if(TARGET ${dep})
      get_target_property(type ${dep} TYPE)
      get_target_property(imported ${dep} IMPORTED)
      if(NOT imported AND (type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY"))
        hil_fuzz_instrument(${dep})
      endif()
    endif()
  endforeach()
endfunction()

function(hil_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SECONDS" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_SECONDS)
    set(ARG_SECONDS 30)
  endif()
  set(tgt fuzz_${name})
  add_executable(${tgt} ${ARG_SOURCES})
  target_compile_options(${tgt} PRIVATE -fsanitize=fuzzer ${HIL_FUZZ_FLAGS})
  target_link_options(${tgt} PRIVATE -fsanitize=fuzzer ${HIL_FUZZ_FLAGS})
  target_link_libraries(${tgt} PRIVATE ${ARG_LIBS})
  hil_project_target(${tgt})
  foreach(lib IN LISTS ARG_LIBS)
    hil_fuzz_instrument(${lib})
  endforeach()
  add_dependencies(hil_fuzzers ${tgt})
  add_test(NAME ${tgt}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${tgt}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/scratch/${name}
                   ${ARG_SECONDS})
  math(EXPR timeout "${ARG_SECONDS} + 120")
  set_tests_properties(${tgt} PROPERTIES LABELS "fuzz" TIMEOUT ${timeout})
endfunction()

# The fuzz tier's budget in `./hil test`: about a minute of wall time on 2 cores (ctest runs two
# targets at a time): 30 s for the DroneCAN codec, 15 s for each loader and the log reader. Longer
# runs: ./hil fuzz NAME --time S (docs/faults.md, "Fuzzing", has the figures).

# DroneCAN: frame reassembly and decoding of every catalog type from arbitrary frame sequences.
hil_add_fuzzer(dronecan SOURCES fuzz_dronecan.cpp LIBS hil_dronecan SECONDS 30)
# candump logs: every line through parse_candump_line (round trip), the whole input through CandumpReader.
hil_add_fuzzer(candump SOURCES fuzz_candump.cpp LIBS hil_bus SECONDS 15)
# The loaders: scenario files (harness), world files (plant), parameter files (controller), fault schedules.
hil_add_fuzzer(scenario SOURCES fuzz_scenario.cpp LIBS hil_harness_core SECONDS 15)
hil_add_fuzzer(world SOURCES fuzz_world.cpp LIBS hil_plant_world SECONDS 15)
hil_add_fuzzer(params SOURCES fuzz_params.cpp LIBS hil_control_params SECONDS 15)
hil_add_fuzzer(faults SOURCES fuzz_faults.cpp LIBS hil_plant_faults SECONDS 15)
