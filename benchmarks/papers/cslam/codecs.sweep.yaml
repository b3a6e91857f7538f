# The weaker codecs in the CSLAM loop (channel ideal), five seeds.
#   cslam-sim sweep benchmarks/papers/cslam/codecs.sweep.yaml --out results/cslam/codecs --workers 2
scenario: ../../scenarios/default.yaml
seeds: [1, 2, 3, 4, 5]
set: [comms.channel.kind=ideal]
variants:
  id: [codec.kind=id]
  pca-f: [codec.kind=pca-f]
  pca-s: [codec.kind=pca-s]
  sgp-50: [codec.kind=sgp, codec.inducing=50]   # packet size close to IDO's
