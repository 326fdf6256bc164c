# End-to-end: the built command line on shipped scenarios, results checked in the database.
robocoop_test(test_cli SOURCES test_cli.cpp LIBS SQLite::SQLite3)
add_dependencies(test_cli robocoop)
# End to end through the connector: serve-sim and one agent process per robot on loopback.
robocoop_test(test_connector_cli SOURCES test_connector_cli.cpp LIBS robocoop_environment)
add_dependencies(test_connector_cli robocoop)
# Interop with the standard client: roslibjs (Node.js) drives a serve-sim robot over rosbridge.
robocoop_test(test_roslibjs SOURCES test_roslibjs.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_roslibjs robocoop)
# serve-sim alone: what it refuses from clients, its own watchdog in simulated time, its limits.
robocoop_test(test_serve_sim_cli SOURCES test_serve_sim_cli.cpp LIBS robocoop_environment)
add_dependencies(test_serve_sim_cli robocoop)
# The safety layer and the generated suite end to end: generate, blind robots, injected planner
# failures, a CI-sized slice of the suite with a lossy radio and failing solves.
robocoop_test(test_safety_cli SOURCES test_safety_cli.cpp LIBS SQLite::SQLite3)
add_dependencies(test_safety_cli robocoop)
