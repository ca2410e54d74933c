# Unity builds for the compiling CI presets.
#
# Why: CI time is nearly all compilation, and in a multi-source target most of each file's
# compile is the same headers parsed again (Eigen, GoogleTest, the codec's and the stages'
# headers). A unity build compiles a target's sources as a few combined translation units,
# so those headers are parsed once a batch instead of once a file.
#
# Opt-in per target (usv_unity_build), and only when USV_UNITY_BUILD is ON: the host-asan,
# aarch64 and host-float presets. OFF in host-debug (clang-tidy reads its
# compile_commands.json and must see each source on its own, compiling from its own
# includes), host-release (the demo and the golden trajectories) and fuzz.
#
# A target may opt in only when its sources share no internal name: two files' anonymous
# namespaces become one in a batch. Helpers used by several files belong in one internal
# header (tests/support/ for the tests'); fixtures that differ from file to file (the stage
# tests' Rigs) live in a namespace named after their file. The normal (non-unity) presets
# keep proving that each file includes what it uses. And a target opts in only after its
# tests passed in a unity build: a name in one file's anonymous namespace can silently
# take the place of a header's name in the next file of the batch, which no compiler
# error reports.
#
# Precompiled headers (cmake/Pch.cmake) combine with this: CMake force-includes the PCH
# into each batch file just as into each source, and a target that reuses a holder's PCH
# (REUSE_FROM) keeps doing so. A source with its own compile definitions or options is
# compiled on its own (CMake leaves it out of the batches).

option(USV_UNITY_BUILD "Compile opted-in targets as combined translation units (CI build time)"
       OFF)
set(USV_UNITY_BATCH_SIZE 8 CACHE STRING "Sources per unity translation unit (USV_UNITY_BUILD)")

# usv_unity_build(target... [ALONE source...]): turn on the unity build of each target when
# USV_UNITY_BUILD is ON. Call it after the target has all its sources.
# - ALONE names sources (relative to the calling directory, the targets') that stay
#   translation units of their own: explicit-instantiation files, whose time is code
#   generation that a batch does not shorten but would put on a two-core build's critical
#   path.
# - The batches are as many as USV_UNITY_BATCH_SIZE gives, and as even as they can be:
#   10 sources make two batches of 5, not one of 8 and one of 2 (each batch is compiled
#   on one core, so the largest one is what the build waits for).
function(usv_unity_build)
  if(NOT USV_UNITY_BUILD)
    return()
  endif()
  cmake_parse_arguments(PARSE_ARGV 0 U "" "" "ALONE")
  if(U_ALONE)
    set_source_files_properties(${U_ALONE} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  list(LENGTH U_ALONE n_alone)
  foreach(t ${U_UNPARSED_ARGUMENTS})
    get_target_property(srcs ${t} SOURCES)
    list(FILTER srcs INCLUDE REGEX "\\.(c|cc|cpp|cxx)$")
    list(LENGTH srcs n)
    math(EXPR n "${n} - ${n_alone}")
    if(n LESS 1)
      set(n 1)
    endif()
    math(EXPR batches "(${n} + ${USV_UNITY_BATCH_SIZE} - 1) / ${USV_UNITY_BATCH_SIZE}")
    math(EXPR size "(${n} + ${batches} - 1) / ${batches}")
    set_target_properties(${t} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH
                                          UNITY_BUILD_BATCH_SIZE ${size})
  endforeach()
endfunction()
