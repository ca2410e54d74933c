# Tests of control/ (labels unit;control: the float preset runs label control).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/guidance/CMakeLists.txt")
  add_subdirectory(guidance)
endif()
