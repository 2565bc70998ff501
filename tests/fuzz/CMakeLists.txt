# Fuzz targets (docs/HARDENING.md). Each is built twice:
# - here, with the project's compiler and a replay driver, as a test replaying the committed
#   corpus tests/fuzz/corpus/<target> (in the sanitizer job too, under ASan + UBSan);
# - with -DCOPLAN_FUZZ=ON and clang (tests/fuzz/run.sh), as a libFuzzer program fuzz_<target>.
option(COPLAN_FUZZ "Build the libFuzzer programs (needs clang)" OFF)

function(coplan_fuzz_target name)
  add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${name}_replay PRIVATE ${ARGN})
  add_test(NAME Fuzz.${name}.CorpusReplaysClean COMMAND fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(Fuzz.${name}.CorpusReplaysClean PROPERTIES LABELS fuzz)
  if(COPLAN_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

coplan_fuzz_target(scenario coplan_mission_config)
coplan_fuzz_target(sensor_grid coplan_config)
coplan_fuzz_target(netcdf coplan_config)
coplan_fuzz_target(topic_json coplan_wire)
coplan_fuzz_target(inbound coplan_wire)
coplan_fuzz_target(ws_protocol coplan_viewer_protocol)
coplan_fuzz_target(cdr coplan_wire)
