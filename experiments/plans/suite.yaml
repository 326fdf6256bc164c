# The generated benchmark suite (docs/suite.md): 300 scenarios nobody tuned, seeds 1-300 across
# seven families, every setting at its default. `make suite` runs it into out/suite/ and prints
# the report:
#   build/robocoop batch experiments/plans/suite.yaml --db out/suite/results.sqlite
#   build/robocoop report out/suite/results.sqlite
robocoop-batch: 1
name: suite
generate:
  - { family: cross, count: 50, seed: 1 }
  - { family: swap, count: 50, seed: 51 }
  - { family: pass, count: 50, seed: 101 }
  - { family: corridor, count: 50, seed: 151 }
  - { family: clutter, count: 50, seed: 201 }
  - { family: formation, count: 25, seed: 251 }
  - { family: landmark, count: 25, seed: 276 }
record: { every: 0.5 }
