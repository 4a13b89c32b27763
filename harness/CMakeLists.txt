# The hil CLI. Depends on bus/, controller/ and plant/ (never the other way round).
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
)
target_include_directories(hil PRIVATE src)
target_link_libraries(hil PRIVATE hil_bus CLI11::CLI11)
hil_project_target(hil)
add_dependencies(hil_apps hil)
install(TARGETS hil RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
