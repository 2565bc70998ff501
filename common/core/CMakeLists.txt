coplan_core_library(coplan_common_core src/terms.cpp src/random.cpp src/grid.cpp src/spline.cpp src/field_source.cpp src/exact_field.cpp src/sensor_grid_field.cpp src/gridded_field.cpp src/fisher.cpp)
target_include_directories(coplan_common_core PUBLIC include)
coplan_layer(coplan_common_core 10)
