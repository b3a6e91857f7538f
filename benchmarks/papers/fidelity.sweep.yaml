# CSLAM runs behind results/fidelity.md (the ID(O) paper's Tables IV, V and VII on our
# default scenario): each run also scores DR and true poses, so DR needs no variant.
#   python -m cslam_sim sweep benchmarks/papers/fidelity.sweep.yaml --out results/fidelity/cslam --workers 1 --quiet
scenario: ../scenarios/default.yaml
seeds: [1, 2, 3, 4, 5]
variants:
  ideal_ido: [comms.channel.kind=ideal, codec.kind=ido]   # Table IV setting
  net_ido: [codec.kind=ido]                               # Table V: 200 bps channel
  ideal_png: [comms.channel.kind=ideal, codec.kind=png]
  ideal_pca-f: [comms.channel.kind=ideal, codec.kind=pca-f]
