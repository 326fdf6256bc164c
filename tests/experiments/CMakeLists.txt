# experiments tests: the scenario loader (errors located in their file, defaults, --set,
# groups, the settings log).
robocoop_test(test_scenario
  SOURCES test_scenario_errors.cpp test_scenario_loading.cpp
  LIBS robocoop_experiments nlohmann_json::nlohmann_json)

# The loaders of IODA interaction and matrix files: the NetLogo IODA 3.0 text (every syntax
# feature, every error class located), YAML inline and in files, their consistency with a
# scenario's families, and `robocoop check` on them.
robocoop_test(test_ioda_files
  SOURCES test_ioda_netlogo.cpp test_ioda_scenario.cpp test_ioda_check_cli.cpp
  LIBS robocoop_experiments robocoop_interactions)

# The flatness planner in whole runs of the shipped scenarios (swaps, the seed's triangle).
robocoop_test(test_planning_runs SOURCES test_planning_runs.cpp LIBS robocoop_experiments)

# `run --svg`'s error panel (the seed's Fig. 3) from synthetic samples: which curves, their
# values, downsampling, well-formed output.
robocoop_test(test_trajectory_plot SOURCES test_trajectory_plot.cpp LIBS robocoop_experiments)

# Tracking and formations in whole runs: the triangle demo's targets, sliding mode against
# Kanayama, a formation through a turn, re-anchoring a slowed robot's plan.
robocoop_test(test_tracking_runs SOURCES test_tracking_runs.cpp LIBS robocoop_experiments)

# Car-like robots in whole runs: goals behind obstacles reached within the steering limit.
robocoop_test(test_car_like_runs SOURCES test_car_like_runs.cpp LIBS robocoop_experiments)

# Localisation in whole runs: odometry dead reckoning, its drift, the localisation metric.
robocoop_test(test_localisation_runs SOURCES test_localisation_runs.cpp LIBS robocoop_experiments)
robocoop_test(test_perception_runs SOURCES test_perception_runs.cpp LIBS robocoop_experiments)
# Generated scenarios: every family loads, holds only what a user writes first, over the stated
# ranges; `generate:` plans and the report per family.
robocoop_test(test_generate SOURCES test_generate.cpp LIBS robocoop_experiments SQLite::SQLite3 nlohmann_json::nlohmann_json)
robocoop_test(test_batch SOURCES test_batch.cpp LIBS robocoop_experiments SQLite::SQLite3 nlohmann_json::nlohmann_json)
robocoop_test(test_background_sink SOURCES test_background_sink.cpp LIBS robocoop_experiments)
robocoop_test(test_replay_html SOURCES test_replay_html.cpp LIBS robocoop_experiments)
