find_package(nlohmann_json REQUIRED)
# Shared by both backends: the QoS table and topic names.
add_library(coplan_transport_base STATIC src/qos.cpp)
target_include_directories(coplan_transport_base PUBLIC include)

# Each backend compiles against its own generated header (both are named coplan.h).
add_library(coplan_transport_fast STATIC src/fast_backend.cpp)
target_link_libraries(coplan_transport_fast PUBLIC coplan_transport_base PRIVATE coplan_idl_fast)

add_library(coplan_transport_cyclone STATIC src/cyclone_backend.cpp)
target_link_libraries(coplan_transport_cyclone PUBLIC coplan_transport_base PRIVATE coplan_idl_cyclone)

add_library(coplan_transport STATIC src/participant.cpp src/json_codec.cpp)
target_link_libraries(coplan_transport PUBLIC coplan_transport_fast coplan_transport_cyclone coplan_transport_base Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json)
