# environment tests: geometry, obstacle map, integration, sensors, radio, collisions, robot grid,
# random streams.
robocoop_test(test_environment
  SOURCES
    test_geometry.cpp
    test_obstacle_map.cpp
    test_integration.cpp
    test_sensors.cpp
    test_radio.cpp
    test_simulator.cpp
    test_robot_grid.cpp
    test_random.cpp
    test_rosbridge_protocol.cpp
  LIBS robocoop_environment
)
# The connector: its WebSocket transport (against misbehaving peers written with Beast itself),
# the rosbridge broker behind serve-sim, and the robot's body behind an agent.
robocoop_test(test_connector_links
  SOURCES test_websocket_link.cpp test_rosbridge_broker.cpp test_rosbridge_robot.cpp
  LIBS robocoop_environment Boost::headers Threads::Threads
)
