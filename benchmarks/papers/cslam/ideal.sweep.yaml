# Targets of the codec alone (the paper's VIII-B setting): channel ideal, DR noise 0.05.
#   cslam-sim sweep benchmarks/papers/cslam/ideal.sweep.yaml --out results/cslam/ideal --workers 2
scenario: ../../scenarios/default.yaml
seeds: [1, 2, 3, 4, 5]
set: [comms.channel.kind=ideal]
variants:
  ido: [codec.kind=ido]
  png: [codec.kind=png]
  dr: [server.frontend.kind=none]
