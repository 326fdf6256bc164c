# The generated suite (suite.yaml) with a radio that loses 20 % of the messages and delivers the
# rest 0.2 s late (docs/suite.md): the safety layer's margins for message age at work.
#   build/robocoop batch experiments/plans/suite-radio.yaml --db out/suite-radio/results.sqlite
robocoop-batch: 1
name: suite-radio
generate:
  - { family: cross, count: 50, seed: 1 }
  - { family: swap, count: 50, seed: 51 }
  - { family: pass, count: 50, seed: 101 }
  - { family: corridor, count: 50, seed: 151 }
  - { family: clutter, count: 50, seed: 201 }
  - { family: formation, count: 25, seed: 251 }
  - { family: landmark, count: 25, seed: 276 }
sweep:
  radio: [{ loss: 0.2, latency: 0.2 }]
record: { every: 0.5 }
