robocoop_test(test_behaviours
  SOURCES test_pose.cpp test_tracking.cpp test_sliding_mode.cpp test_reactive_planner.cpp test_actuation.cpp
          test_wheel_loop.cpp
          test_neighbour_table.cpp test_strategy_functions.cpp
  LIBS robocoop_behaviours)
robocoop_test(test_planning
  SOURCES test_bspline.cpp test_flatness.cpp test_section.cpp test_guide.cpp test_section_program.cpp
          test_flatness_planner.cpp
  LIBS robocoop_behaviours)
robocoop_test(test_car_like SOURCES test_car_like.cpp LIBS robocoop_behaviours)

# Localisation: algebraic differentiators (exactness, noise, streaming) and the mono-landmark
# localiser (Theorem 1 of the seed, singularities, noise), the EKF baseline.
robocoop_test(test_localisation
  SOURCES test_algebraic_differentiator.cpp test_mono_landmark.cpp test_ekf_bearing.cpp
          test_landmark_seek.cpp
  LIBS robocoop_behaviours)

# Perception: range scans to obstacle estimates (clusters, circle fits, split-and-merge).
robocoop_test(test_perception SOURCES test_scan_obstacles.cpp LIBS robocoop_behaviours)

# Safety: the barrier filter alone (pairs, walls, corners, stale and silent neighbours, cars,
# infeasible starts) and its 2-variable programme against brute force.
robocoop_test(test_safety SOURCES test_halfplane_qp.cpp test_barrier_filter.cpp LIBS robocoop_behaviours)
