# DR noise study, the part behind the paper's inlier-rate trend (Fig. 18a: no packet
# loss): dr_noise.yaml's loss-0 runs of seeds 1-5. They are the same runs (same resolved
# scenario and seed, so the same run_id), so running dr_noise.yaml into the same folder
# afterwards reuses them and adds 40 % loss and seeds 6-10.
#
#   cslam-sim sweep scenarios/sweeps/dr_noise_quick.yaml --out results/sweeps/dr_noise --workers 2
#   cslam-sim sweep scenarios/sweeps/dr_noise.yaml --out results/sweeps/dr_noise --workers 2  # the rest
#   cslam-sim report results/sweeps/dr_noise
#
# 6 codecs x 5 noise levels x 5 seeds = 150 runs of the default mission.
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
  dr_noise:
    set: ["vehicles.*.dr.noise_level"]
    values: [0.01, 0.02, 0.03, 0.04, 0.05]
  comms.map_loss: [0.0]
