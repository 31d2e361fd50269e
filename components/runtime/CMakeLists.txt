# zenith::runtime: lifecycle, parameters, registry and in-process channels of components,
# and lifecycle control over DDS.
zenith_library(runtime SOURCES src/component.cpp src/component_runner.cpp src/lifecycle_endpoint.cpp
               src/container.cpp)
target_link_libraries(zenith_runtime PUBLIC zenith::core zenith::dds PRIVATE yaml-cpp ${CMAKE_DL_LIBS})
