coplan_core_library(coplan_netsim_core core/src/netsim_core.cpp)
target_include_directories(coplan_netsim_core PUBLIC core/include)
add_executable(coplan-netsim main.cpp)
target_link_libraries(coplan-netsim PRIVATE coplan_netsim_core coplan_process)
