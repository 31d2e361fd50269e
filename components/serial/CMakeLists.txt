# zenith::serial: serial devices and pseudo-terminals for the sensors Zenith emulates.
zenith_library(serial SOURCES src/serial_port.cpp src/line_rate.cpp)
target_link_libraries(zenith_serial PUBLIC zenith::core)
