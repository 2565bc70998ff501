coplan_core_library(coplan_mapper_core core/src/observer.cpp core/src/mapper_core.cpp core/src/ensemble.cpp
                    core/src/source_model.cpp core/src/levenberg_marquardt.cpp core/src/mapper_stage.cpp
                    core/src/outage_log.cpp core/src/release_identifier.cpp)
target_include_directories(coplan_mapper_core PUBLIC core/include)
target_link_libraries(coplan_mapper_core PUBLIC coplan_common_core coplan_fusion_core coplan_mission_layout)
coplan_layer(coplan_mapper_core 52)

# The role's options from a scenario.
add_library(coplan_mapper_config STATIC config/src/mapper_config.cpp)
target_include_directories(coplan_mapper_config PUBLIC config/include)
target_link_libraries(coplan_mapper_config PUBLIC coplan_mapper_core coplan_layout_config)
coplan_layer(coplan_mapper_config 60)

# The stage's map on the wire (no DDS: the wire structs).
add_library(coplan_mapper_wire STATIC wire/src/map_wire.cpp)
target_include_directories(coplan_mapper_wire PUBLIC wire/include)
target_link_libraries(coplan_mapper_wire PUBLIC coplan_mapper_core coplan_wire)
coplan_layer(coplan_mapper_wire 60)

add_executable(coplan-mapper node/main.cpp node/mapper_node.cpp)
target_link_libraries(coplan-mapper PRIVATE coplan_node coplan_io coplan_mapper_config coplan_mapper_wire
                      coplan_fusion_wire coplan_mission_replica)
