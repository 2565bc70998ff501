# What every run writes (trace.csv, map.nc, summary.json, the figures), for coplan-sim and
# coplan-mapper alike.
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(NETCDFCXX REQUIRED IMPORTED_TARGET netcdf-cxx4)
add_library(coplan_io STATIC src/run_outputs.cpp src/map_recorder.cpp src/figures.cpp src/run_recorder.cpp)
target_include_directories(coplan_io PUBLIC include)
target_link_libraries(coplan_io PUBLIC coplan_mapper_core coplan_mission_layout coplan_config
                      PRIVATE PkgConfig::NETCDFCXX nlohmann_json::nlohmann_json)
coplan_layer(coplan_io 65)
