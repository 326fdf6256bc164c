# Scenario and plan loading, the runner, the SQLite recorder, reports and the command line.

# The default strategy is built into the program (src/default_strategy.cpp.in).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/ioda/robots.interactions ROBOCOOP_DEFAULT_INTERACTIONS)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/ioda/robots.matrix ROBOCOOP_DEFAULT_MATRIX)
configure_file(src/default_strategy.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_strategy.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/ioda/robots.interactions
             ${CMAKE_CURRENT_SOURCE_DIR}/ioda/robots.matrix)

add_library(robocoop_experiments
  ${CMAKE_CURRENT_BINARY_DIR}/default_strategy.cpp
  src/diagnostics.cpp
  src/config_reader.cpp
  src/scenario_loader.cpp
  src/ioda_netlogo.cpp
  src/ioda_yaml.cpp
  src/worker_pool.cpp
  src/runner.cpp
  src/fleet.cpp
  src/database.cpp
  src/summary.cpp
  src/trajectory_plot.cpp
  src/background_sink.cpp
  src/generate.cpp
  src/batch_plan.cpp
  src/batch_runner.cpp
  src/report.cpp
  src/suite_report.cpp
  src/sweep_plot.cpp
  src/replay_html.cpp
  src/cli/cli.cpp
  src/cli/batch_command.cpp
  src/cli/merge_command.cpp
  src/cli/generate_command.cpp
  src/cli/report_command.cpp
  src/cli/run_command.cpp
  src/cli/check_command.cpp
  src/cli/scenario_input.cpp
  src/cli/agent_command.cpp
  src/cli/serve_sim_command.cpp
)
target_include_directories(robocoop_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(robocoop_experiments
  PUBLIC robocoop_interactions robocoop_engine robocoop_agents robocoop_environment
         robocoop_behaviours
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json SQLite::SQLite3 CLI11::CLI11 Threads::Threads
          robocoop_options)

# The command line, at build/robocoop.
add_executable(robocoop src/cli/main.cpp)
target_link_libraries(robocoop PRIVATE robocoop_experiments robocoop_options)
set_target_properties(robocoop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
