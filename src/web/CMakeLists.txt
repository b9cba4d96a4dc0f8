# The live web console inside mbemud (docs/web.md): Boost.Beast HTTP and WebSocket on its own
# thread, JSON with nlohmann-json, the pages compiled in (cmake/embed_files.cmake).
find_package(nlohmann_json 3 REQUIRED)

set(MBEMU_WEB_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/console.css
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/console.js)
string(REPLACE ";" "," MBEMU_WEB_ASSETS_ARG "${MBEMU_WEB_ASSETS}")
set(MBEMU_WEB_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(OUTPUT ${MBEMU_WEB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${MBEMU_WEB_ASSETS_CPP} -DFILES=${MBEMU_WEB_ASSETS_ARG}
    -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${MBEMU_WEB_ASSETS} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the web console's assets")

mbemu_library(web SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/http_guard.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/json_views.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/chart.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/web_server.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/console.cpp
    ${MBEMU_WEB_ASSETS_CPP}
  PUBLIC_DEPS mbemu::daemon mbemu::geo nlohmann_json::nlohmann_json Boost::boost Threads::Threads
  PRIVATE_DEPS ZLIB::ZLIB)
