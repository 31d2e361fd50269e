# The zenith command line.
add_executable(zenith
  zenith/main.cpp
  zenith/cli.cpp
  zenith/json.cpp
  zenith/commands/all_commands.cpp
  zenith/commands/calibrate_command.cpp
  zenith/commands/detect_command.cpp
  zenith/commands/landmark_commands.cpp
  zenith/commands/localize_command.cpp
  zenith/commands/map_commands.cpp
  zenith/commands/simulate_command.cpp
  zenith/commands/self_check_command.cpp
  zenith/commands/dds_cli.cpp
  zenith/commands/dds_commands.cpp
  zenith/commands/monitor_command.cpp
  zenith/commands/fleet_check_command.cpp
  zenith/commands/calibration_request_command.cpp
  zenith/commands/security_commands.cpp
  zenith/commands/stargazer_command.cpp
)
target_include_directories(zenith PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/zenith)
target_link_libraries(zenith PRIVATE zenith::core zenith::camera zenith::messages zenith::runtime
  zenith::security
  opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json PkgConfig::CAIRO)
zenith_target_defaults(zenith)
install(TARGETS zenith RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
