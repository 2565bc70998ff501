coplan_core_library(coplan_mapper_core core/src/observer.cpp core/src/mapper_core.cpp core/src/ensemble.cpp core/src/source_model.cpp core/src/mapper_stage.cpp core/src/outage_log.cpp)
target_include_directories(coplan_mapper_core PUBLIC core/include)
target_link_libraries(coplan_mapper_core PUBLIC coplan_common_core coplan_fusion_core)

add_executable(coplan-mapper node/main.cpp node/mapper_node.cpp)
target_link_libraries(coplan-mapper PRIVATE coplan_node coplan_io coplan_mapper_core)
