# Localisation with one landmark (the seed's Theorem 1): two robots that are given no initial
# pose find theirs from the bearing of landmark L1, their compass and their odometry, then drive
# to their goals on that estimate alone, past an obstacle each. The sensors are those of the
# issue's target: bearing and compass noise 0.002 rad, odometry noise 0.5 %.
# Until its estimate has settled (position std 5 cm) a robot seeks fixes: it turns until the
# landmark is abeam and circles it slowly (docs/localisation.md). Compare the baselines with
#   robocoop run experiments/scenarios/landmark.yaml --set families.Robot.localisation.method=ekf-bearing
# (or odometry): both start from the true pose, which mono-landmark is never given.
robocoop: 1
name: landmark
seed: 5
duration: 90
stop_when: all_goals_reached
world:
  bounds: { min: [-3, -4], max: [14, 10] }
  obstacles:
    - { id: O1, circle: { center: [6, -0.5], radius: 0.8 } }
    - { id: O2, polygon: [[7, 6], [8, 6], [8, 7.5], [7, 7.5]] }
  landmarks:
    - { id: L1, position: [5, 3, 1.0] }
families:
  Robot:
    limits: { v_max: 0.4, w_max: 1.0, a_max: 0.4, dw_max: 2.0 }
    sensors:
      bearing: { noise_std: 0.002 }
      compass: { noise_std: 0.002 }
      odometry: { noise_std: 0.005 }
    localisation: { method: mono-landmark, landmark: L1, window: 0.5 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [11, 0] }
  - { id: R2, family: Robot, pose: [0, 6.5, 0], goal: [11, 6.5] }
record: { every: 0.1 }
