# zenith::security: DDS Security keystores in ROS 2's layout (SROS2), with OpenSSL.
find_package(OpenSSL 3 REQUIRED)
zenith_library(security SOURCES src/keystore.cpp)
target_link_libraries(zenith_security PUBLIC zenith::core PRIVATE OpenSSL::Crypto)
