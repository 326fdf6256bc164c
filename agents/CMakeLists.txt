# Agent families and the robot's block pipeline; bodies are reached only through RobotIO.
add_library(robocoop_agents
  src/robot.cpp
  src/safety_block.cpp
  src/flatness_navigator.cpp
)
target_include_directories(robocoop_agents PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(robocoop_agents PUBLIC robocoop_behaviours robocoop_environment
                      PRIVATE robocoop_options)
