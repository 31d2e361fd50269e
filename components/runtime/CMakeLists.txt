# zenith::runtime: lifecycle, parameters, registry and in-process channels of components,
# and lifecycle control over DDS.
zenith_library(runtime SOURCES src/component.cpp src/parameters.cpp src/component_runner.cpp src/lifecycle_endpoint.cpp src/lifecycle_client.cpp src/status.cpp src/diagnostics.cpp
               src/container.cpp src/memory.cpp)
target_link_libraries(zenith_runtime PUBLIC zenith::core zenith::dds PRIVATE yaml-cpp ${CMAKE_DL_LIBS})
# Component libraries are also looked up in the build tree (ComponentLibraryDirs).
target_compile_definitions(zenith_runtime PRIVATE
  ZENITH_COMPONENT_BUILD_DIR="$<TARGET_FILE_DIR:zenith_components>")
