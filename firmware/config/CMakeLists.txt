# usv_fw_config: board.toml / mission.toml parsing and validation (toml++, no exceptions).
# Runs once at start-up, before the loop; the structs it fills are fixed-size.
file(GLOB USV_FW_CONFIG_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(usv_fw_config STATIC ${USV_FW_CONFIG_SOURCES})
target_include_directories(usv_fw_config PUBLIC include)
# usv_control: geodesy (waypoints_deg -> local frame) and the compiled horizon pairs.
target_link_libraries(usv_fw_config PRIVATE usv_tomlpp usv_control usv_warnings)
# Its sources all parse toml++ (header-only): one batch parses it once.
usv_unity_build(usv_fw_config)
