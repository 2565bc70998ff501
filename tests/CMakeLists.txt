find_package(GTest REQUIRED)
find_package(nlohmann_json REQUIRED)
include(GoogleTest)

# coplan_test(name SOURCES... LIBS ... [LABELS ...])
function(coplan_test name)
  cmake_parse_arguments(T "NETNS;SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(T_NETNS)
    # Every test process in its own network namespace (loopback only); must be set before discovery.
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_SOURCE_DIR}/dds/netns_run.sh)
  endif()
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COPLAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)  # wall-clock deadlines: not run beside other tests on a 2-core machine
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${serial})
endfunction()

# Unit tests, one binary per module (its pure core and nothing above it).
coplan_test(common_core_test SOURCES core/terms_test.cpp core/spline_test.cpp core/field_source_test.cpp core/exact_field_test.cpp core/percentile_test.cpp core/fisher_test.cpp
            LIBS coplan_common_core LABELS core)
coplan_test(fusion_core_test SOURCES core/kf_test.cpp core/rls_test.cpp core/consensus_test.cpp core/shape_test.cpp
            LIBS coplan_fusion_core coplan_agent_core LABELS core)
coplan_test(mapper_core_test SOURCES core/observer_test.cpp core/ensemble_test.cpp core/source_model_test.cpp core/identifier_test.cpp
            core/outage_log_test.cpp core/levenberg_marquardt_test.cpp LIBS coplan_mapper_core LABELS core)
coplan_test(planner_core_test SOURCES core/planner_test.cpp LIBS coplan_planner_core LABELS core)
coplan_test(agent_core_test SOURCES core/k30_test.cpp core/sample_align_test.cpp core/tracking_test.cpp LIBS coplan_agent_core LABELS core)
coplan_test(robot_core_test SOURCES core/unicycle_test.cpp LIBS coplan_robot_core LABELS core)
coplan_test(mission_layout_test SOURCES core/step_budget_test.cpp core/peer_watch_test.cpp LIBS coplan_mission_layout
            LABELS core)
coplan_test(mission_test SOURCES core/options_test.cpp core/pipeline_test.cpp LIBS coplan_sim_core LABELS core)
coplan_test(netsim_core_test SOURCES core/netsim_test.cpp LIBS coplan_netsim_core LABELS core)
coplan_test(baselines_core_test SOURCES core/baselines_test.cpp LIBS coplan_baselines_core LABELS core)
coplan_test(config_test SOURCES config/config_test.cpp config/key_mapping_test.cpp config/truth_file_test.cpp config/truth_solvers_test.cpp LIBS coplan_mission_config LABELS config)
coplan_test(sim_test SOURCES sim/acceptance_test.cpp sim/cli_test.cpp sim/sensor_grid_test.cpp sim/co2_lab_test.cpp sim/ensemble_acceptance_test.cpp LIBS coplan_mission_config coplan_io coplan_sim_core LABELS sim)
add_dependencies(sim_test coplan-sim)
# Every schema key with a dozen hostile values, one coplan-sim run each (label keys: a few minutes).
coplan_test(every_key_test SOURCES sim/every_key_test.cpp LIBS coplan_mission_config nlohmann_json::nlohmann_json
            LABELS keys)
add_dependencies(every_key_test coplan-sim)
coplan_test(consensus_sim_test SOURCES sim/consensus_test.cpp LIBS nlohmann_json::nlohmann_json LABELS sim)
add_dependencies(consensus_sim_test coplan-sim)
coplan_test(baselines_cli_test SOURCES sim/baselines_cli_test.cpp LIBS nlohmann_json::nlohmann_json LABELS sim)
add_dependencies(baselines_cli_test coplan-baselines)

# DDS tests: each test process runs in its own network namespace (loopback only).
coplan_test(interop_test NETNS SOURCES dds/interop_test.cpp LIBS coplan_transport LABELS interop)
coplan_test(topic_tool_test NETNS SOURCES dds/topic_tool_test.cpp LIBS coplan_transport LABELS dds)
add_dependencies(topic_tool_test coplan-topic)

# The pure-core rule can fail: a core that links Protobuf must not configure.
add_test(NAME CoreCheck.RefusesACoreLinkingProtobuf
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/cmake/bad_core -B ${CMAKE_CURRENT_BINARY_DIR}/bad_core
                 -DCOPLAN_SOURCE_DIR=${PROJECT_SOURCE_DIR})
set_tests_properties(CoreCheck.RefusesACoreLinkingProtobuf PROPERTIES
  PASS_REGULAR_EXPRESSION "pure core 'bad_core' links 'protobuf::libprotobuf'" LABELS build)
# The layering rules can fail: an undeclared include, a core including a JSON header, a forbidden
# link each stop the configure step naming the file or link; the same libraries layered right pass.
foreach(bad none include core link rank unranked)
  add_test(NAME CoreCheck.Layers_${bad}
           COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/cmake/bad_layers -B ${CMAKE_CURRENT_BINARY_DIR}/bad_layers_${bad}
                   -DCOPLAN_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DBAD=${bad})
endforeach()
set_tests_properties(CoreCheck.Layers_none PROPERTIES PASS_REGULAR_EXPRESSION "includes of 3 targets and 1 link rules checked" LABELS build)
set_tests_properties(CoreCheck.Layers_include PROPERTIES
  PASS_REGULAR_EXPRESSION "b/b.cpp \\(target lib_b\\) includes coplan/a.hpp of lib_a, which lib_b does not link" LABELS build)
set_tests_properties(CoreCheck.Layers_core PROPERTIES
  PASS_REGULAR_EXPRESSION "c/c.cpp \\(pure core lib_c\\) includes <nlohmann/json.hpp>" LABELS build)
set_tests_properties(CoreCheck.Layers_link PROPERTIES PASS_REGULAR_EXPRESSION "lib_d links lib_a: lib_d is below lib_a" LABELS build)
set_tests_properties(CoreCheck.Layers_rank PROPERTIES
  PASS_REGULAR_EXPRESSION "lib_a \\(layer 10\\) links lib_d \\(layer 20\\): a library links only lower layers" LABELS build)
set_tests_properties(CoreCheck.Layers_unranked PROPERTIES
  PASS_REGULAR_EXPRESSION "coplan_e has no layer: give it one with coplan_layer" LABELS build)
coplan_test(equivalence_test NETNS SOURCES dds/equivalence_test.cpp LIBS nlohmann_json::nlohmann_json LABELS equivalence)
add_dependencies(equivalence_test coplan-launch coplan-sim)
coplan_test(launch_test NETNS SERIAL SOURCES dds/launch_test.cpp LIBS nlohmann_json::nlohmann_json LABELS launch)
add_dependencies(launch_test coplan-launch)
coplan_test(robot_test NETNS SERIAL SOURCES dds/robot_test.cpp LIBS nlohmann_json::nlohmann_json LABELS launch)
add_dependencies(robot_test coplan-launch coplan-sim external_robot)
coplan_test(security_test NETNS SERIAL SOURCES dds/security_test.cpp LIBS coplan_transport nlohmann_json::nlohmann_json LABELS security)
add_dependencies(security_test coplan-launch coplan-topic)
coplan_test(flood_test NETNS SERIAL SOURCES dds/flood_test.cpp LIBS coplan_transport nlohmann_json::nlohmann_json LABELS security)
add_dependencies(flood_test coplan-launch)

# Outputs: map.nc (NetCDF library) and the figures (decoded with matplotlib).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDFCXX_T REQUIRED IMPORTED_TARGET netcdf-cxx4)
coplan_test(map_nc_test SOURCES io/map_nc_test.cpp LIBS PkgConfig::NETCDFCXX_T LABELS io)
add_dependencies(map_nc_test coplan-sim)
add_test(NAME Figures.FourPngsDecodeWithTheirSizeAndAreNotBlank
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/io/figures_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR}/deploy/scenarios)
set_tests_properties(Figures.FourPngsDecodeWithTheirSizeAndAreNotBlank PROPERTIES LABELS io)
coplan_test(netcdf_truth_test SOURCES io/netcdf_truth_test.cpp LIBS coplan_mission_config coplan_sim_core PkgConfig::NETCDFCXX_T LABELS io)

# Multi-host rehearsal: namespaces, veth, a private subnet (root only; skipped otherwise).
coplan_test(multihost_test SERIAL SOURCES net/multihost_test.cpp LIBS nlohmann_json::nlohmann_json LABELS multihost)
add_dependencies(multihost_test coplan-launch coplan-sim coplan-netsim)

# Container deployment checks that need no Docker engine (compose syntax, image contents, entrypoint).
add_test(NAME Container.ComposeDockerfileAndEntrypoint
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/container_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(Container.ComposeDockerfileAndEntrypoint PROPERTIES LABELS deploy)

# The container deployment for real (podman, as root): the image's `prebuilt` target with this
# build's programs, the compose mission (exit codes, outputs, D-hat), a mission stopped by SIGTERM
# once every container is healthy, nothing left behind. Skipped (77) where podman cannot run a
# container. deploy/test.sh starts `check.sh --prepare` beside the build, so the base images are
# made by the time this runs (check.sh waits for it on a lock; the timeout covers making them here).
add_test(NAME Container.ComposeMissionUnderPodman
         COMMAND ${PROJECT_SOURCE_DIR}/deploy/container/check.sh --prebuilt ${PROJECT_BINARY_DIR} --stop-after 3 --hosts)
set_tests_properties(Container.ComposeMissionUnderPodman PROPERTIES LABELS container SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 1800)

# Steady-state allocation counts (own binary: it replaces the global operator new).
coplan_test(alloc_test SOURCES core/alloc_test.cpp LIBS coplan_sim_core LABELS core)

# Wire conversions of the node library (no DDS opened).
coplan_test(node_wire_test SOURCES node/wire_test.cpp LIBS coplan_fusion_wire coplan_agent_core LABELS core)
coplan_test(discovery_options_test SOURCES core/discovery_options_test.cpp LIBS coplan_node_cli LABELS core)
coplan_test(wire_types_test SOURCES node/wire_types_test.cpp node/ros2_map_test.cpp LIBS coplan_wire LABELS core)
coplan_test(cdr_vendor_test SOURCES dds/cdr_vendor_test.cpp LIBS coplan_wire coplan_transport_fast LABELS core)
coplan_test(viewer_view_test SOURCES viewer/view_test.cpp LIBS coplan_viewer_protocol nlohmann_json::nlohmann_json LABELS core)
coplan_test(inbound_test SOURCES node/inbound_test.cpp LIBS coplan_wire LABELS core)
coplan_test(line_output_test SOURCES node/line_output_test.cpp LIBS coplan_process LABELS core)
coplan_test(realtime_sched_test SOURCES node/realtime_sched_test.cpp LIBS coplan_process LABELS core)
coplan_test(k30_port_test SOURCES node/k30_port_test.cpp LIBS coplan_serial nlohmann_json::nlohmann_json LABELS core)
add_dependencies(k30_port_test coplan-agent)
add_subdirectory(fuzz)

# The live view and the recordings, end to end with third-party clients (tests/viewer/client:
# npm ci there, deploy/install-deps.sh). Each case in its own network namespace.
foreach(case live realtime recording play robust page secure)
  add_test(NAME Viewer.${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds/netns_run.sh /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.py
                   ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/viewer ${case})
  set_tests_properties(Viewer.${case} PROPERTIES LABELS viewer TIMEOUT 300)
endforeach()
# The ROS 2 package's messages are what idl/coplan.idl gives (tools/ros2_msgs.py).
add_test(NAME Ros2.MsgFilesAreMadeFromTheIdl COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/ros2_msgs.py --check)
set_tests_properties(Ros2.MsgFilesAreMadeFromTheIdl PROPERTIES LABELS "core;ros2")
add_test(NAME Ros2.TypeHashIsRos2s COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros2/type_hash_test.py)
set_tests_properties(Ros2.TypeHashIsRos2s PROPERTIES LABELS "core;ros2")
# --naming ros2: a live mission read and steered by a client written from ROS 2's conventions
# only (a C program on the DDS IDL ROS 2 makes of coplan_msgs, built with idlc), on each vendor.
add_executable(coplan_ros2_client ros2/ros2_client.c)
target_link_libraries(coplan_ros2_client PRIVATE coplan_idl_ros2_cyclone coplan_idl_std_cyclone m)
foreach(vendor fast cyclone mixed)
  add_test(NAME Ros2.AClientOfRos2ConventionsReadsAndSteersAMission_${vendor}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds/netns_run.sh /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros2/ros2_client_test.py
                   ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} $<TARGET_FILE:coplan_ros2_client> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/ros2 ${vendor})
  set_tests_properties(Ros2.AClientOfRos2ConventionsReadsAndSteersAMission_${vendor} PROPERTIES LABELS "dds;ros2" TIMEOUT 300)
endforeach()
# The benchmarks' percentile is the C++ one (nearest rank).
add_test(NAME Bench.PercentileIsTheNearestRank COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/percentile_test.py)
set_tests_properties(Bench.PercentileIsTheNearestRank PROPERTIES LABELS core)
# bench/family.py --check --bounds kinds fails when a kind's bound is missed.
add_test(NAME Bench.TheKindsCheckFailsOnAMissedBound COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/family_check_test.py)
set_tests_properties(Bench.TheKindsCheckFailsOnAMissedBound PROPERTIES LABELS core)
# coplan-bound: the Cramer-Rao bound of a leak run's unknowns, scaling as the noise.
add_test(NAME Bench.TheBoundOfALeakRun COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/bound_test.py
         $<TARGET_FILE_DIR:coplan-sim>)
set_tests_properties(Bench.TheBoundOfALeakRun PROPERTIES LABELS sim)

# The tree's own rules (tools/dev/check_tree.sh): layers by include, sizes of files and functions,
# the README's length, the generated key reference, no issue numbers in comments, the format.
foreach(check layers sizes readme keys comments format)
  add_test(NAME Tree.${check} COMMAND ${PROJECT_SOURCE_DIR}/tools/dev/check_tree.sh ${check})
  set_tests_properties(Tree.${check} PROPERTIES LABELS build SKIP_RETURN_CODE 77)
endforeach()
