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
# One target each, so that each builds and runs alone.
foreach(connector_test test_websocket_link test_rosbridge_broker test_rosbridge_robot)
  robocoop_test(${connector_test}
    SOURCES ${connector_test}.cpp
    LIBS robocoop_environment Boost::headers Threads::Threads
  )
endforeach()
