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
# header; the normal (non-unity) presets keep proving that each file includes what it uses.
#
# Precompiled headers (cmake/Pch.cmake) combine with this: CMake force-includes the PCH
# into each batch file just as into each source, and a target that reuses a holder's PCH
# (REUSE_FROM) keeps doing so. A source with its own compile definitions or options is
# compiled on its own (CMake leaves it out of the batches).

option(USV_UNITY_BUILD "Compile opted-in targets as combined translation units (CI build time)"
       OFF)
set(USV_UNITY_BATCH_SIZE 8 CACHE STRING "Sources per unity translation unit (USV_UNITY_BUILD)")

# usv_unity_build(target...): turn on the unity build of each target when USV_UNITY_BUILD is ON.
function(usv_unity_build)
  if(NOT USV_UNITY_BUILD)
    return()
  endif()
  foreach(t ${ARGN})
    set_target_properties(${t} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH
                                          UNITY_BUILD_BATCH_SIZE ${USV_UNITY_BATCH_SIZE})
  endforeach()
endfunction()
