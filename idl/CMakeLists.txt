# The IDL is the one wire contract; code for both vendors is generated at build time into
# separate directories (both generators name their header coplan.h).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(COPLAN_IDL ${CMAKE_CURRENT_SOURCE_DIR}/coplan.idl)
set(FAST_OUT ${CMAKE_CURRENT_BINARY_DIR}/fast)
set(FAST_GEN ${FAST_OUT}/coplan.cxx ${FAST_OUT}/coplan.h ${FAST_OUT}/coplanPubSubTypes.cxx ${FAST_OUT}/coplanPubSubTypes.h)
add_custom_command(OUTPUT ${FAST_GEN}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FAST_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${FAST_OUT} ${COPLAN_IDL} > ${FAST_OUT}/fastddsgen.log 2>&1
  DEPENDS ${COPLAN_IDL}
  COMMENT "fastddsgen coplan.idl")
add_library(coplan_idl_fast STATIC ${FAST_GEN})
target_include_directories(coplan_idl_fast PUBLIC ${FAST_OUT})
target_link_libraries(coplan_idl_fast PUBLIC fastcdr fastrtps)
set_target_properties(coplan_idl_fast PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(coplan_idl_fast PRIVATE -w)
coplan_layer(coplan_idl_fast 15)

idlc_generate(TARGET coplan_idl_cyclone_gen FILES ${COPLAN_IDL})  # into this binary dir
add_library(coplan_idl_cyclone INTERFACE)
target_link_libraries(coplan_idl_cyclone INTERFACE coplan_idl_cyclone_gen CycloneDDS::ddsc)
