find_package(nlohmann_json REQUIRED)
# Shared by both backends: the QoS table and topic names.
add_library(coplan_transport_base STATIC src/qos.cpp)
target_include_directories(coplan_transport_base PUBLIC include)

# Each backend compiles against its own generated header (both are named coplan.h).
add_library(coplan_transport_fast STATIC src/fast_backend.cpp)
target_link_libraries(coplan_transport_fast PUBLIC coplan_transport_base PRIVATE coplan_idl_fast)

add_library(coplan_transport_cyclone STATIC src/cyclone_backend.cpp)
target_link_libraries(coplan_transport_cyclone PUBLIC coplan_transport_base PRIVATE coplan_idl_cyclone)

# The wire types' JSON codec and inbound checks: no DDS (fuzzed and sanitized on their own).
add_library(coplan_wire STATIC src/json_codec.cpp src/inbound.cpp)
target_include_directories(coplan_wire PUBLIC include)
target_link_libraries(coplan_wire PRIVATE nlohmann_json::nlohmann_json)

add_library(coplan_transport STATIC src/participant.cpp)
target_link_libraries(coplan_transport PUBLIC coplan_transport_fast coplan_transport_cyclone coplan_transport_base coplan_wire Threads::Threads)
