# Four robots swap places across a 6 m circle, each driven by its own `robocoop agent` process
# through rosbridge, their bodies simulated by `robocoop serve-sim` (docs/connector.md):
#   build/robocoop serve-sim experiments/scenarios/connector-swap.yaml --listen 127.0.0.1:9090 &
#   for r in G1 G2 G3 G4; do
#     build/robocoop agent experiments/scenarios/connector-swap.yaml --id $r --connect ws://127.0.0.1:9090 &
#   done; wait
# The same file runs in one process too: build/robocoop run experiments/scenarios/connector-swap.yaml
robocoop: 1
name: connector-swap
seed: 3
duration: 60
stop_when: all_goals_reached
world:
  bounds: { min: [-5, -5], max: [5, 5] }
radio: { range: 10.0, latency: 0.05, loss: 0.0 }
families:
  Robot:
    radius: 0.2
    limits: { v_max: 0.5, w_max: 1.5, a_max: 0.5, dw_max: 3.0 }
    sensors: { range: { max: 3.0, beams: 24, noise_std: 0.01 } }
    planner: { method: flatness-bspline, keep_right: 0.6 }
    # Each robot's topics are /<id>/cmd_vel, /<id>/odom, /<id>/scan, ...; the swarm talks on
    # /robocoop/swarm. A robot whose odometry stops for 0.3 s is stopped.
    connector: { ros: ros2, timeout: 0.3 }
agents:
  - { group: G, family: Robot, count: 4, layout: circle, center: [0, 0], radius: 3, goals: antipodal }
ioda: { interactions: ../ioda/robots.interactions, matrix: ../ioda/no-cooperation.matrix }
record: { every: 0.1 }
