# zenith_target_defaults(<target>): the compile settings every zenith target shares.
# Warnings are PRIVATE so that consumers of installed targets never inherit them.
function(zenith_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<BOOL:${ZENITH_WERROR}>:-Werror>)
  # Uninitialised Eigen matrices show up as NaN in debug builds instead of silently
  # holding garbage.
  target_compile_definitions(${target} PRIVATE $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)
endfunction()

# zenith_library(<name> SOURCES ... ): a library target zenith_<name> with the alias
# zenith::<name>, public headers under <folder>/include, installed and exported.
function(zenith_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(zenith_${name} ${ARG_SOURCES})
  add_library(zenith::${name} ALIAS zenith_${name})
  set_target_properties(zenith_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME zenith_${name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_include_directories(zenith_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  zenith_target_defaults(zenith_${name})
  install(TARGETS zenith_${name} EXPORT zenithTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
