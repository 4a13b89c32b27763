# Compile settings shared by every target of the project.
#
# hil_project_target(<target>) puts the project's warning policy on a target: warnings are errors on
# project code only; third-party headers (Simbody, Eigen, ...) are included as SYSTEM headers.
# Floating-point contraction is off everywhere so that the same source gives the same bits on x86-64
# and aarch64 (an FMA rounds once where a multiply-add rounds twice); lockstep logs depend on it.

set(HIL_WARNINGS -Wall -Wextra -Wpedantic -Werror)
add_compile_options(-ffp-contract=off)

if(HIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # -O1 with line tables only (these come after the build type's -O2 -g on the command line, so they
  # win): the sanitizers' own manual recommends -O1, and this tree builds in well under half the time
  # of -O2 -g (a heavy harness file: 49 s -> 21 s) while every report still names file and line.
  add_compile_options(-O1 -g1)
  # GCC's -Wmaybe-uninitialized is unreliable under -fsanitize=address (GCC's manual says so): with
  # GCC 12 it fires inside libstdc++'s own <regex> and <functional> once ASan instruments them. It
  # stays an error in the release build, which compiles the same code without the sanitizers.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND HIL_WARNINGS -Wno-maybe-uninitialized)
  endif()
endif()

function(hil_project_target target)
  target_compile_options(${target} PRIVATE ${HIL_WARNINGS})
endfunction()
