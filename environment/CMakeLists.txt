# The simulated world (geometry, obstacles, landmarks, radio, sensors, integration) and, behind
# the same RobotIO interface, the connectors to real robots. Uses behaviours' plain value types
# and motion models, never its algorithms.
add_library(robocoop_environment
  src/geometry.cpp
  src/world.cpp
  src/obstacle_map.cpp
  src/robot_grid.cpp
  src/sensors.cpp
  src/radio.cpp
  src/simulator.cpp
  # Real hardware (docs/connector.md): rosbridge v2 over WebSocket.
  src/connectors/rosbridge_protocol.cpp
  src/connectors/websocket_link.cpp
  src/connectors/websocket_server.cpp
  src/connectors/websocket_client.cpp
  src/connectors/rosbridge_broker.cpp
  src/connectors/rosbridge_robot.cpp
)
target_include_directories(robocoop_environment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(robocoop_environment PUBLIC robocoop_behaviours Eigen3::Eigen
                      nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE Boost::headers robocoop_options)
