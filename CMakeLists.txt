cmake_minimum_required(VERSION 3.20)
project(coplan VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# No -ffast-math anywhere: results must be bit-reproducible for a fixed seed.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(COPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COPLAN_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

include(cmake/CoreCheck.cmake)

# Every program lands in build/bin (coplan-launch finds its siblings there).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_compile_definitions(COPLAN_VERSION="${PROJECT_VERSION}")

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(common/process)
add_subdirectory(common/wire)
add_subdirectory(common/transport)
add_subdirectory(common/config)
add_subdirectory(fusion)
add_subdirectory(mapper)
add_subdirectory(planner)
add_subdirectory(agent)
add_subdirectory(agent/serial)
add_subdirectory(robot)
add_subdirectory(mission)
add_subdirectory(sim)
add_subdirectory(viewer)
add_subdirectory(tools)
add_subdirectory(launch)
add_subdirectory(examples)
add_subdirectory(bench)

if(COPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

coplan_check_pure_cores()
# The layers (docs/ARCHITECTURE.md): the ranks (coplan_layer) keep every link downward; these
# rules say what some targets must never reach, however ranked.
foreach(t coplan_process coplan_wire coplan_transport_base coplan_transport coplan_config coplan_node_cli
          coplan_common_core coplan_mission_layout coplan_layout_config coplan_node)
  coplan_forbid_links(${t} "^coplan_(sim|fusion|mapper|planner|agent|robot)_core$|^coplan_mission$"
                      "the ground and the node hold no role's core")
endforeach()
coplan_forbid_links(coplan_process "^coplan_" "the process conventions depend on nothing of coplan")
coplan_forbid_links(coplan_wire "coplan_transport|coplan_idl|fastrtps|fastcdr|ddsc|CycloneDDS" "the wire contract has no DDS")
coplan_forbid_links(coplan-topic "coplan_(common|fusion|mapper|planner|agent|sim|mission|config|io|baselines|layout)|protobuf|NETCDF"
                    "coplan-topic is DDS and the wire types only")
coplan_forbid_links(coplan-netsim "coplan_(fusion|mapper|planner|agent|sim|mission|config|io|transport|wire|layout)|protobuf|NETCDF|fastrtps|ddsc"
                    "coplan-netsim is a packet switch: no estimation, configuration or DDS")
foreach(t coplan-agent coplan-fusion coplan-mapper coplan-planner coplan-launch coplan-robot-sim)
  coplan_forbid_links(${t} "^coplan_sim" "a role process runs its stage over DDS, not the in-process loop")
endforeach()
# A role's process links the cores it runs, no other (an edit of one core rebuilds its users only).
coplan_forbid_links(coplan-fusion "^coplan_(mapper|planner|agent|robot)_core$|^coplan_mission$" "coplan-fusion runs the fusion core")
coplan_forbid_links(coplan-mapper "^coplan_robot_core$"
                    "coplan-mapper runs the mapper core (the replicated ensemble's recorder: the mission pipeline)")
coplan_forbid_links(coplan-planner "^coplan_(mapper|agent|robot)_core$|^coplan_mission$" "coplan-planner runs the planner core")
coplan_forbid_links(coplan-agent "^coplan_robot_core$"
                    "coplan-agent runs the agent core, its consensus share and (replicated) the mission pipeline")
coplan_forbid_links(coplan-robot-sim "^coplan_(fusion|mapper|planner)_core$|^coplan_mission$" "coplan-robot-sim is a robot stand-in")
coplan_check_layers()
