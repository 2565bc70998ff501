# The wire contract: the plain message structs, their JSON and CDR codecs and the inbound checks;
# no DDS (fuzzed and sanitized on their own).
find_package(nlohmann_json REQUIRED)
# The IDL's text, for the "omgidl" schema of recordings and the Foxglove pass-through.
set(_idl ${PROJECT_SOURCE_DIR}/idl/coplan.idl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_idl})
file(READ ${_idl} COPLAN_IDL_TEXT)
configure_file(src/coplan_idl.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/coplan_idl.cpp @ONLY)
add_library(coplan_wire STATIC src/messages.cpp src/json_codec.cpp src/inbound.cpp src/cdr_codec.cpp src/ros2_std.cpp src/ros2_map.cpp
                               ${CMAKE_CURRENT_BINARY_DIR}/coplan_idl.cpp)
target_include_directories(coplan_wire PUBLIC include)
target_link_libraries(coplan_wire PRIVATE nlohmann_json::nlohmann_json)
coplan_layer(coplan_wire 20)
