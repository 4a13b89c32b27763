# hil_build_info: this build's software version and VCS commit, as every binary reports them
# (hil-controller's GetNodeInfo, hil's identity check of an external controller, the reports).
#
# The commit is taken from git at configure time (`git rev-parse HEAD` of the source tree). A new
# commit re-runs the configure step (the HEAD file and the branch's ref are configure dependencies),
# which regenerates one small source file, so only that file is compiled again. Without git (a source
# tarball) or outside a work tree, the commit is unknown: GetNodeInfo then leaves the VCS-commit flag
# of its software version cleared.
set(HIL_VCS_COMMIT "")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --verify -q HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE hil_head
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE hil_rc ERROR_QUIET)
  if(hil_rc EQUAL 0 AND hil_head MATCHES "^[0-9a-f]+$")
    string(SUBSTRING "${hil_head}" 0 8 HIL_VCS_COMMIT)
    # Re-configure when HEAD moves: the HEAD file, the ref it names, and packed-refs.
    set(hil_paths HEAD packed-refs)
    execute_process(COMMAND ${GIT_EXECUTABLE} symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                    OUTPUT_VARIABLE hil_ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(hil_ref)
      list(APPEND hil_paths ${hil_ref})
    endif()
    foreach(p ${hil_paths})
      execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --git-path ${p} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                      OUTPUT_VARIABLE hil_path OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(hil_path)
        get_filename_component(hil_path "${hil_path}" ABSOLUTE BASE_DIR ${CMAKE_SOURCE_DIR})
        if(EXISTS "${hil_path}")
          set_property(DIRECTORY ${CMAKE_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${hil_path}")
        endif()
      endif()
    endforeach()
  endif()
endif()
if(HIL_VCS_COMMIT)
  set(HIL_VCS_COMMIT_KNOWN true)
  set(HIL_VCS_COMMIT_HEX "0x${HIL_VCS_COMMIT}U")
else()
  set(HIL_VCS_COMMIT_KNOWN false)
  set(HIL_VCS_COMMIT_HEX "0U")
endif()
message(STATUS "hil ${PROJECT_VERSION}, commit ${HIL_VCS_COMMIT}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/build_info.cpp.in ${CMAKE_BINARY_DIR}/generated/build_info.cpp @ONLY)
