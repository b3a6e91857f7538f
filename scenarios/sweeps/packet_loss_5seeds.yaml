# Packet loss study, first half: seeds 1-5 of packet_loss.yaml (the same runs, so the
# full file run into the same folder afterwards reuses them and adds seeds 6-10).
# TTT CSLAM with each codec as 0-80 % of the submaps are lost (the ID(O) paper's
# Section VIII-D, Fig. 13: consistency error and computation time vs packet loss, DR
# noise level 0.05, channel without data-rate limit).
#
# One fixed seabed (terrain.seed) for every run: a seed varies the DR draws, the sensing
# noise and which submaps are lost, as the paper's repeated runs do. The lost submaps are
# drawn from their own stream, so the same seed loses the same submaps under every codec
# and the per-seed codec ratios of the report are paired.
# sgp at 50 inducing cells: a packet size close to IDO's.
#
#   cslam-sim sweep scenarios/sweeps/packet_loss_5seeds.yaml --out results/sweeps/packet_loss --workers 2
#   cslam-sim sweep scenarios/sweeps/packet_loss.yaml --out results/sweeps/packet_loss --workers 2  # + seeds 6-10
#   cslam-sim report results/sweeps/packet_loss
#
# 6 codecs x 5 losses x 5 seeds = 150 runs of the default mission.
scenario: ../default.yaml
seeds: {start: 1, count: 5}
set: [terrain.seed=1, comms.channel.kind=ideal]
variants:
  png: [codec.kind=png]
  ido: [codec.kind=ido]
  id: [codec.kind=id]
  pca-f: [codec.kind=pca-f]
  pca-s: [codec.kind=pca-s]
  sgp: [codec.kind=sgp, codec.inducing=50]
grid:
  comms.map_loss: [0.0, 0.2, 0.4, 0.6, 0.8]
