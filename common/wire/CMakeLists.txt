# The wire contract: the plain message structs, their JSON codec and the inbound checks; no DDS
# (fuzzed and sanitized on their own).
find_package(nlohmann_json REQUIRED)
add_library(coplan_wire STATIC src/messages.cpp src/json_codec.cpp src/inbound.cpp)
target_include_directories(coplan_wire PUBLIC include)
target_link_libraries(coplan_wire PRIVATE nlohmann_json::nlohmann_json)
coplan_layer(coplan_wire 20)
