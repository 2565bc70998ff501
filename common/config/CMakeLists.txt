# The scenario, generically: the schema (scenario.proto), strict JSON, --set, the schema's own
# admissible values, the keys whose default depends on others, and the truth field's inputs
# (recordings, NetCDF grids, the simulated PDE shared through a file). No role's options.
find_package(Protobuf REQUIRED)
find_package(nlohmann_json REQUIRED)
protobuf_generate_cpp(SCENARIO_PB_SRC SCENARIO_PB_HDR proto/scenario.proto)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDFCXX_CFG REQUIRED IMPORTED_TARGET netcdf-cxx4)
add_library(coplan_config STATIC src/schema.cpp src/strict_json.cpp src/overrides.cpp src/load_scenario.cpp
            src/scenario_defaults.cpp src/field_config.cpp src/sensor_grid_csv.cpp src/netcdf_field.cpp
            src/truth_file.cpp ${SCENARIO_PB_SRC})
target_include_directories(coplan_config PUBLIC include ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(coplan_config PUBLIC coplan_common_core coplan_process protobuf::libprotobuf
                      PRIVATE PkgConfig::NETCDFCXX_CFG nlohmann_json::nlohmann_json)
coplan_layer(coplan_config 40)
