# zenith::runtime: lifecycle, parameters and registry of components.
zenith_library(runtime SOURCES src/component.cpp)
target_link_libraries(zenith_runtime PUBLIC zenith::core PRIVATE yaml-cpp)
