# World Magnetic Model (control/include/usv/control/geomag.hpp): published test values,
# an independent implementation's fixture, the date rule, float and double.
# Labelled unit and control like tests/control (a directory property: gtest_discover_tests'
# PROPERTIES keeps only the first item of a list).
set_property(DIRECTORY APPEND PROPERTY LABELS control)
add_executable(usv_geomag_test geomag_test.cpp)
target_link_libraries(usv_geomag_test PRIVATE usv_control usv_warnings GTest::gtest_main)
target_compile_definitions(usv_geomag_test PRIVATE
                           USV_GEOMAG_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The references are read as double; comparing float results promotes them on purpose.
set_property(SOURCE geomag_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-double-promotion)
gtest_discover_tests(usv_geomag_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
