find_package(GTest REQUIRED)
include(GoogleTest)

# coplan_test(name SOURCES... LIBS ... [LABELS ...])
function(coplan_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE COPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COPLAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

coplan_test(core_test
  SOURCES core/terms_test.cpp core/spline_test.cpp core/field_source_test.cpp core/kf_test.cpp
          core/rls_test.cpp core/observer_test.cpp core/planner_test.cpp
  LIBS coplan_sim_core LABELS core)
coplan_test(config_test SOURCES config/config_test.cpp LIBS coplan_config LABELS config)
coplan_test(sim_test SOURCES sim/acceptance_test.cpp sim/cli_test.cpp LIBS coplan_config coplan_io LABELS sim)
add_dependencies(sim_test coplan-sim)
