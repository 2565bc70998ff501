coplan_core_library(coplan_fusion_core core/src/cooperative_kf.cpp core/src/fixed_lag_smoother.cpp core/src/rls.cpp
                    core/src/consensus_fusion.cpp core/src/formation_fusion.cpp core/src/formation_shape.cpp)
target_include_directories(coplan_fusion_core PUBLIC core/include)
target_link_libraries(coplan_fusion_core PUBLIC coplan_common_core coplan_mission_layout)
coplan_layer(coplan_fusion_core 50)

# The role's options from a scenario, and its outputs on the wire (no DDS: the wire structs).
add_library(coplan_fusion_config STATIC config/src/fusion_config.cpp)
target_include_directories(coplan_fusion_config PUBLIC config/include)
target_link_libraries(coplan_fusion_config PUBLIC coplan_fusion_core coplan_layout_config)
coplan_layer(coplan_fusion_config 60)
add_library(coplan_fusion_wire STATIC wire/src/fusion_wire.cpp)
target_include_directories(coplan_fusion_wire PUBLIC wire/include)
target_link_libraries(coplan_fusion_wire PUBLIC coplan_fusion_core coplan_wire)
coplan_layer(coplan_fusion_wire 60)

add_executable(coplan-fusion node/main.cpp node/fusion_node.cpp)
target_link_libraries(coplan-fusion PRIVATE coplan_node coplan_fusion_config coplan_fusion_wire)
