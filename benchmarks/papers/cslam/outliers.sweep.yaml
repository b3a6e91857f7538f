# GNC robustness: 20 % of accepted loop closures replaced by random false ones (ideal
# channel, IDO); compared with the clean `ido` variant of ideal.sweep.yaml (same seeds) and
# with the oracle that drops the same share of closures instead.
#   cslam-sim sweep benchmarks/papers/cslam/outliers.sweep.yaml --out results/cslam/outliers --workers 2
scenario: ../../scenarios/default.yaml
seeds: [1, 2, 3, 4, 5]
set: [comms.channel.kind=ideal, codec.kind=ido]
variants:
  false20: [server.false_loop_closures=0.2]
  drop20: [server.false_loop_closures=0.2, server.false_mode=drop]
