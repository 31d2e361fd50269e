# zenith_container LAUNCH.yaml: hosts components listed in a launch file.
add_executable(zenith_container main.cpp)
target_link_libraries(zenith_container PRIVATE zenith::runtime)
zenith_target_defaults(zenith_container)
install(TARGETS zenith_container RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
