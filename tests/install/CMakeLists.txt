# The installed package (label install, ~1 min: an install, a staged install, a downstream build):
# install_test.sh. Not in the sanitizer tree: its static libraries carry ASan's instrumentation,
# which a downstream project built without the sanitizers cannot link.
if(NOT HIL_SANITIZE)
  add_test(NAME install.package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work ${CMAKE_CXX_COMPILER})
  set_tests_properties(install.package PROPERTIES LABELS "install;integration" TIMEOUT 600)
endif()
