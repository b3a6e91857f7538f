# DR noise study, seeds 1-5: dr_noise.yaml's runs without and with 40 % packet loss for the
# first five seeds (the paper's Figs. 17-18 settings at half its draws). They are the same
# runs (same resolved scenario and seed, so the same run_id) as in dr_noise.yaml, and the
# loss-0 ones are dr_noise_quick.yaml's: run into the same folder, each file adds only the
# runs the folder does not hold yet.
#
#   cslam-sim sweep scenarios/sweeps/dr_noise_5seeds.yaml --out results/sweeps/dr_noise --workers 2
#   cslam-sim sweep scenarios/sweeps/dr_noise.yaml --out results/sweeps/dr_noise --workers 2  # seeds 6-10
#   cslam-sim report results/sweeps/dr_noise
#
# 6 codecs x 5 noise levels x 2 losses x 5 seeds = 300 runs of the default mission.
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
  comms.map_loss: [0.0, 0.4]
