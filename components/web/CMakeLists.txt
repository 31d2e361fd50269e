# zenith::web: the web monitor (zenith monitor --web, zenith::WebMonitorComponent): the
# fleet's state for pages (FleetView), its DDS subscriptions (FleetSubscriptions) and the
# HTTP server (WebServer, cpp-httplib) with the page compiled in from assets/.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
set(ZENITH_WEB_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/app.js
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/stream_worker.js
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/style.css
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/favicon.svg)
string(REPLACE ";" "|" ZENITH_WEB_ASSET_LIST "${ZENITH_WEB_ASSETS}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
          -DNAMESPACE=zenith::web::assets -DFILES=${ZENITH_WEB_ASSET_LIST}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  DEPENDS ${ZENITH_WEB_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  COMMENT "Embedding the web monitor's page" VERBATIM)
zenith_library(web SOURCES src/fleet_view.cpp src/fleet_subscriptions.cpp src/web_server.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_include_directories(zenith_web PRIVATE src)
target_link_libraries(zenith_web PUBLIC zenith::core zenith::dds
  PRIVATE zenith::messages zenith::runtime nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB)
