# The generated suite (suite.yaml) against what it is measured with (docs/suite.md): the default
# strategy and no cooperation, each with and without the safety layer: 4 x 300 runs. (The seed's
# cooperation table read literally has an interactions file of its own: a copy of this plan with
# `ioda.interactions: [../ioda/seed-table.interactions]`, `ioda.matrix: [../ioda/seed-table.matrix]`.)
#   build/robocoop batch experiments/plans/suite-compare.yaml --db out/suite-compare/results.sqlite
robocoop-batch: 1
name: suite-compare
generate:
  - { family: cross, count: 50, seed: 1 }
  - { family: swap, count: 50, seed: 51 }
  - { family: pass, count: 50, seed: 101 }
  - { family: corridor, count: 50, seed: 151 }
  - { family: clutter, count: 50, seed: 201 }
  - { family: formation, count: 25, seed: 251 }
  - { family: landmark, count: 25, seed: 276 }
sweep:
  ioda.matrix: [../ioda/robots.matrix, ../ioda/no-cooperation.matrix]
  families.Robot.safety.method: [barrier, none]
  ioda.interactions: [../ioda/robots.interactions]
record: { every: 0.5, poses: false }
