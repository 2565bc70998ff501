# Layering violations: configuring this must fail (checked by CTest), naming the violation.
#   -DBAD=include  lib_b includes lib_a's header without linking lib_a
#   -DBAD=core     a pure core includes a JSON header
#   -DBAD=link     a target links what a coplan_forbid_links rule forbids it
#   -DBAD=rank     a library links one of its own layer or above (lib_a, layer 10, links lib_d, layer 20)
#   -DBAD=unranked a coplan_ library without a layer
#   -DBAD=none     the same libraries, layered correctly: configures
cmake_minimum_required(VERSION 3.20)
project(bad_layers CXX)
find_package(Eigen3 REQUIRED NO_MODULE)
include(${COPLAN_SOURCE_DIR}/cmake/CoreCheck.cmake)
set(COPLAN_LAYER_ROOT ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(G ${COPLAN_LAYER_ROOT})
file(WRITE ${G}/a/include/coplan/a.hpp "#pragma once\nint a();\n")
file(WRITE ${G}/a/a.cpp "#include \"coplan/a.hpp\"\nint a() { return 1; }\n")
file(WRITE ${G}/b/b.cpp "#include \"coplan/a.hpp\"\nint b() { return a(); }\n")
file(WRITE ${G}/c/c.cpp "#include <nlohmann/json.hpp>\nint c() { return 2; }\n")
file(WRITE ${G}/d/d.cpp "int d() { return 3; }\n")
add_library(lib_a STATIC ${G}/a/a.cpp)
target_include_directories(lib_a PUBLIC ${G}/a/include)
add_library(lib_b STATIC ${G}/b/b.cpp)
target_include_directories(lib_b PRIVATE ${G}/a/include)  # compiles, but the dependency is undeclared
if(NOT BAD STREQUAL "include")
  target_link_libraries(lib_b PRIVATE lib_a)
endif()
if(BAD STREQUAL "core")
  coplan_core_library(lib_c ${G}/c/c.cpp)
endif()
add_library(lib_d STATIC ${G}/d/d.cpp)
coplan_forbid_links(lib_d "^lib_a$" "lib_d is below lib_a")
if(BAD STREQUAL "link")
  target_link_libraries(lib_d PRIVATE lib_b)  # lib_b links lib_a: forbidden transitively
endif()
coplan_layer(lib_a 10)
coplan_layer(lib_b 20)
coplan_layer(lib_d 20)
if(BAD STREQUAL "rank")
  target_link_libraries(lib_a PRIVATE lib_d)
endif()
if(BAD STREQUAL "unranked")
  file(WRITE ${G}/e/e.cpp "int e() { return 4; }\n")
  add_library(coplan_e STATIC ${G}/e/e.cpp)
endif()
coplan_check_layers()
