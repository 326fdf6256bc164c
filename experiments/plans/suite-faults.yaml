# The generated suite (suite.yaml) with half of every flatness planner solve failing (an
# injected fault, docs/safety.md): what the fallbacks and the safety layer keep when the planner
# does not deliver.
#   build/robocoop batch experiments/plans/suite-faults.yaml --db out/suite-faults/results.sqlite
robocoop-batch: 1
name: suite-faults
generate:
  - { family: cross, count: 50, seed: 1 }
  - { family: swap, count: 50, seed: 51 }
  - { family: pass, count: 50, seed: 101 }
  - { family: corridor, count: 50, seed: 151 }
  - { family: clutter, count: 50, seed: 201 }
  - { family: formation, count: 25, seed: 251 }
  - { family: landmark, count: 25, seed: 276 }
sweep:
  disturbances: [[{ kind: planner_failure, share: 0.5 }]]
record: { every: 0.5 }
