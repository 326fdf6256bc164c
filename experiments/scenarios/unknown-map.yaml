# Perception: the robots are not given the map (world.map: unknown). They find the obstacles
# with their range scans alone (90 beams, 4 m, 1 cm noise): each scan is clustered, and each
# cluster becomes a fitted circle or straight segments (docs/perception.md), which the flatness
# planner keeps clear of. Four robots cross a field of posts and walls to the opposite side.
robocoop: 1
name: unknown-map
seed: 11
duration: 90
stop_when: all_goals_reached
world:
  map: unknown
  bounds: { min: [-2, -2], max: [16, 16] }
  obstacles:
    - { id: P1, circle: { center: [5, 5], radius: 0.6 } }
    - { id: P2, circle: { center: [9, 9], radius: 0.8 } }
    - { id: P3, circle: { center: [9, 4], radius: 0.5 } }
    - { id: P4, circle: { center: [4, 10], radius: 0.5 } }
    - { id: W1, polygon: [[6.5, 6.5], [7.5, 6.5], [7.5, 7.5], [6.5, 7.5]] }
    - { id: W2, polygon: [[11, 6], [11.4, 6], [11.4, 8.5], [11, 8.5]] }
families:
  Robot:
    sensors: { range: { max: 4.0, beams: 90, noise_std: 0.01 } }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0.785], goal: [14, 14] }
  - { id: R2, family: Robot, pose: [14, 0, 2.356], goal: [0, 14] }
  - { id: R3, family: Robot, pose: [0, 14, -0.785], goal: [14, 0] }
  - { id: R4, family: Robot, pose: [14, 14, -2.356], goal: [0, 0] }
record: { every: 0.1 }
