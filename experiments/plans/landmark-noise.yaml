# How mono-landmark localisation degrades with the bearing and compass noise, and how a longer
# differentiator window helps (docs/localisation.md): 4 x 2 sweep points x 5 seeds = 40 runs.
#   build/robocoop batch experiments/plans/landmark-noise.yaml --db out/landmark-noise.sqlite
robocoop-batch: 1
name: landmark-noise
scenario: ../scenarios/landmark.yaml
seeds: { from: 1, count: 5 }
sweep:
  families.Robot.sensors.bearing.noise_std: [0.001, 0.002, 0.005, 0.01]
  families.Robot.localisation.window: [0.5, 1.0]
record: { every: 0.5 }
