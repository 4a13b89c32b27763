cmake_minimum_required(VERSION 3.25)
project(hil_harness VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Hardware-in-the-loop harness for UAV physical-interaction control")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HIL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HIL_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)
option(HIL_CONTROLLER_ONLY "Build only what hil-controller needs (bus, controller), e.g. for a cross build" OFF)
option(HIL_BUILD_TESTS "Build the tests and benchmarks" ON)

# Compile through ccache when it is installed (./hil installs it): a rebuild of unchanged sources,
# in this tree or in another clone of the project on the same machine, is a cache hit.
option(HIL_CCACHE "Compile through ccache when it is installed" ON)
if(HIL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(HIL_CCACHE_PROGRAM ccache)
  if(HIL_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${HIL_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${HIL_CCACHE_PROGRAM})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HilCompile)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

if(HIL_BUILD_TESTS OR HIL_FUZZ)
  enable_testing()
endif()

# hil_apps: the binaries users run (hil, hil-plant, hil-controller); `./hil run` builds only these.
add_custom_target(hil_apps)

add_subdirectory(bus)
add_subdirectory(controller)
if(NOT HIL_CONTROLLER_ONLY)
  find_package(Simbody REQUIRED)
  add_subdirectory(plant)
  add_subdirectory(harness)
  install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hil/scenarios)
endif()
# The CMake package: `find_package(hil)` in a downstream project gives the libraries as hil::
# imported targets (cmake/hilConfig.cmake.in lists them) and the installed data folders.
include(CMakePackageConfigHelpers)
set(HIL_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/hil)
set(HIL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/hil)
if(HIL_CONTROLLER_ONLY)
  set(HIL_PACKAGE_HAS_PLANT 0)
else()
  set(HIL_PACKAGE_HAS_PLANT 1)
endif()
install(EXPORT hilTargets NAMESPACE hil:: DESTINATION ${HIL_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/hilConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hilConfig.cmake
  INSTALL_DESTINATION ${HIL_INSTALL_CMAKEDIR}
  PATH_VARS HIL_INSTALL_DATADIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hilConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hilConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hilConfigVersion.cmake
  DESTINATION ${HIL_INSTALL_CMAKEDIR})

if(HIL_BUILD_TESTS OR HIL_FUZZ)
  add_subdirectory(tests)
  # The Google Benchmark suites measure the release build; the sanitizer tree (CI's second pass)
  # does not build them unless asked for by name (`cmake --build build/asan --target bench_plant`).
  if(HIL_SANITIZE)
    foreach(b bench_dronecan bench_simbus bench_sweep bench_bench1d bench_plant bench_plant_loop bench_controller
              bench_controller_node)
      if(TARGET ${b})
        set_target_properties(${b} PROPERTIES EXCLUDE_FROM_ALL TRUE)
      endif()
    endforeach()
  endif()
endif()
