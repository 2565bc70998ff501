find_package(nlohmann_json REQUIRED)
# Shared by both backends: the QoS table and topic names.
add_library(coplan_transport_base STATIC src/qos.cpp)
target_include_directories(coplan_transport_base PUBLIC include)
target_link_libraries(coplan_transport_base PUBLIC coplan_wire)
# The ROS 2 type hashes of --naming ros2 (idl/CMakeLists.txt makes them from ros2/coplan_msgs).
target_include_directories(coplan_transport_base PRIVATE ${PROJECT_BINARY_DIR}/idl/ros2_hash)
add_dependencies(coplan_transport_base coplan_ros2_type_hash)
coplan_layer(coplan_transport_base 22)

# Each backend compiles against its own generated headers (both vendors' are named coplan.h and
# coplan_msgs.h, the types of --naming coplan and ros2).
add_library(coplan_transport_fast STATIC src/fast_backend.cpp)
# fast/: the plain <-> generated conversions (the backend's, and the CDR codec test's).
target_include_directories(coplan_transport_fast PUBLIC fast)
target_link_libraries(coplan_transport_fast PUBLIC coplan_transport_base coplan_idl_fast coplan_idl_ros2_fast coplan_idl_std_fast)
coplan_layer(coplan_transport_fast 24)

add_library(coplan_transport_cyclone STATIC src/cyclone_backend.cpp)
target_link_libraries(coplan_transport_cyclone PUBLIC coplan_transport_base PRIVATE coplan_idl_cyclone coplan_idl_ros2_cyclone coplan_idl_std_cyclone)
coplan_layer(coplan_transport_cyclone 24)
# Debian's libddsc0debian installs the DDS Security plugins outside the loader's path.
find_path(COPLAN_CYCLONE_SECURITY_LIBDIR libdds_security_auth.so PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian
          /usr/lib/x86_64-linux-gnu/libddsc0debian NO_DEFAULT_PATH)
if(NOT COPLAN_CYCLONE_SECURITY_LIBDIR)
  set(COPLAN_CYCLONE_SECURITY_LIBDIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian)
  message(STATUS "Cyclone DDS security plugins not found; secure Cyclone participants will fail to start")
endif()
target_compile_definitions(coplan_transport_cyclone PRIVATE COPLAN_CYCLONE_SECURITY_LIBDIR="${COPLAN_CYCLONE_SECURITY_LIBDIR}")


find_package(OpenSSL REQUIRED)
add_library(coplan_transport STATIC src/participant.cpp src/security_check.cpp)
target_link_libraries(coplan_transport PUBLIC coplan_transport_fast coplan_transport_cyclone coplan_transport_base coplan_wire Threads::Threads
                      PRIVATE OpenSSL::Crypto)
coplan_layer(coplan_transport 26)

# The DDS command-line options alone (coplan-topic needs no scenario or estimation core).
add_library(coplan_node_cli STATIC cli/src/node_cli.cpp)
target_include_directories(coplan_node_cli PUBLIC cli/include)
target_link_libraries(coplan_node_cli PUBLIC coplan_process coplan_transport)
coplan_layer(coplan_node_cli 28)
