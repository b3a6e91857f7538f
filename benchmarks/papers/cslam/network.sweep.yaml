# Targets over the default 200 bps protocol channel (the paper's VIII-C setting).
#   cslam-sim sweep benchmarks/papers/cslam/network.sweep.yaml --out results/cslam/network --workers 2
scenario: ../../scenarios/default.yaml
seeds: [1, 2, 3, 4, 5]
variants:
  ido: [codec.kind=ido]
  png: [codec.kind=png]
  dr: [server.frontend.kind=none]
