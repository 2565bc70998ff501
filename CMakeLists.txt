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
add_subdirectory(common/transport)
add_subdirectory(fusion)
add_subdirectory(mapper)
add_subdirectory(planner)
add_subdirectory(agent)
add_subdirectory(common/mission)
add_subdirectory(sim)
add_subdirectory(common/config)
add_subdirectory(common/io)
add_subdirectory(common/node)
add_subdirectory(tools)
add_subdirectory(launch)
add_subdirectory(bench)

if(COPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

coplan_check_pure_cores()
