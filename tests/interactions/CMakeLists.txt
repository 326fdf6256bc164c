# The robot interaction library and the shipped default strategy, through the engine.
robocoop_test(test_interactions SOURCES test_cooperation_table.cpp test_robot_strategy.cpp test_deadlock_strategy.cpp
  test_strategy_runs.cpp
  LIBS robocoop_interactions robocoop_experiments)
