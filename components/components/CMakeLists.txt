# zenith_components: the components, loaded by zenith_container by registered name
# (zenith::CameraComponent, zenith::LocalizerComponent, zenith::MapperComponent,
# zenith::CalibrationComponent, zenith::StarGazerSerialComponent,
# zenith::WebMonitorComponent). Always shared: the container dlopens it.
add_library(zenith_components SHARED
  src/camera_component.cpp
  src/localizer_component.cpp
  src/mapper_component.cpp
  src/calibration_component.cpp
  src/stargazer_serial_component.cpp
  src/web_monitor_component.cpp
)
target_link_libraries(zenith_components PRIVATE zenith::runtime zenith::messages zenith::camera
  zenith::serial zenith::web)
zenith_target_defaults(zenith_components)
install(TARGETS zenith_components LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
