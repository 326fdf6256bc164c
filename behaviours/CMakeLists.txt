# Capabilities: plain values in, plain values out; no engine, no environment (DESIGN.md §1).
add_library(robocoop_behaviours
  src/planning/reactive_planner.cpp
  src/planning/bspline.cpp
  src/planning/flatness.cpp
  src/planning/section.cpp
  src/planning/guide.cpp
  src/planning/section_program.cpp
  src/planning/flatness_planner.cpp
  src/tracking/kanayama.cpp
  src/tracking/formation.cpp
  src/tracking/sliding_mode.cpp
  src/actuation/differential_drive.cpp
  src/actuation/energy.cpp
  src/actuation/wheel_loop.cpp
  src/localisation/algebraic_differentiator.cpp
  src/localisation/mono_landmark.cpp
  src/localisation/landmark_seek.cpp
  src/localisation/ekf_bearing.cpp
  src/perception/scan_obstacles.cpp
  src/communication/neighbour_table.cpp
  src/strategy/strategy_functions.cpp
  src/strategy/way_points.cpp
  src/geometry/shapes.cpp
  src/safety/halfplane_qp.cpp
  src/safety/barrier_filter.cpp
)
target_include_directories(robocoop_behaviours PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(robocoop_behaviours PUBLIC Eigen3::Eigen PRIVATE NLopt::nlopt robocoop_options)
