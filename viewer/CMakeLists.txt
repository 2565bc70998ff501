# The live view and the recordings (docs/GUIDE.md "Watching a mission").
find_package(nlohmann_json REQUIRED)
# What a mission looks like in Foxglove: channels and messages from the wire structs (no DDS).
add_library(coplan_viewer_view STATIC foxglove/src/foxglove_view.cpp foxglove/src/foxglove_schemas.cpp)
target_include_directories(coplan_viewer_view PUBLIC foxglove/include)
target_link_libraries(coplan_viewer_view PUBLIC coplan_wire PRIVATE nlohmann_json::nlohmann_json)
coplan_layer(coplan_viewer_view 60)

# MCAP recordings: the MIT-licensed MCAP C++ library (third_party/mcap), zstd and lz4 from Debian.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_library(coplan_viewer_record STATIC record/src/mcap_log.cpp)
target_include_directories(coplan_viewer_record PUBLIC record/include)
target_include_directories(coplan_viewer_record SYSTEM PRIVATE ${PROJECT_SOURCE_DIR}/third_party/mcap/include)
target_link_libraries(coplan_viewer_record PUBLIC coplan_viewer_view PRIVATE PkgConfig::ZSTD PkgConfig::LZ4)
coplan_layer(coplan_viewer_record 62)

# Every topic of a running mission, read without a queue.
add_library(coplan_viewer_tap STATIC tap/src/mission_tap.cpp)
target_include_directories(coplan_viewer_tap PUBLIC tap/include)
target_link_libraries(coplan_viewer_tap PUBLIC coplan_transport)
coplan_layer(coplan_viewer_tap 62)

# The Foxglove WebSocket protocol (parsing is fuzzed on its own).
add_library(coplan_viewer_protocol STATIC node/ws_protocol.cpp)
target_include_directories(coplan_viewer_protocol PUBLIC node)
target_link_libraries(coplan_viewer_protocol PUBLIC coplan_viewer_view PRIVATE nlohmann_json::nlohmann_json)
coplan_layer(coplan_viewer_protocol 62)

set(_page ${CMAKE_CURRENT_SOURCE_DIR}/node/page/index.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_page})
file(READ ${_page} COPLAN_PAGE_TEXT)
configure_file(node/viewer_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp @ONLY)
# websocketpp (Debian's libwebsocketpp-dev) over standalone Asio (libasio-dev, its dependency).
find_path(WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
add_executable(coplan-foxglove node/main.cpp node/foxglove_node.cpp node/foxglove_server.cpp
                               ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.cpp)
target_include_directories(coplan-foxglove SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE})
target_link_libraries(coplan-foxglove PRIVATE coplan_node_cli coplan_viewer_tap coplan_viewer_protocol Threads::Threads)
