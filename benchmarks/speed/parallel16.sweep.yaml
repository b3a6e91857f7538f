# The 16-run sweep of the parallel-efficiency and kill measurements (results/sweeps/parallel.md):
# two AUVs for 15 simulated minutes over a 1.2 km seabed, png and ido, 8 seeds.
scenario:
  name: parallel16
  duration_s: 900
  terrain: {kind: fractal, extent_m: [1200, 1200], mean_depth_m: 100, relief_m: 50, seed: 7}
  vehicles:
    - name: a
      plan: {kind: lawnmower, origin: [200, 250], heading_deg: 0, leg_length_m: 700, spacing_m: 150, legs: 3}
      altitude_m: 50
      dr: {noise_level: 0.05}
    - name: b
      plan: {kind: lawnmower, origin: [250, 1000], heading_deg: -90, leg_length_m: 700, spacing_m: 150, legs: 3}
      altitude_m: 50
      dr: {noise_level: 0.05}
  submaps: {pings: 120, resolution_m: 5, min_final_pings: 60}
  comms: {channel: {kind: ideal}}
seeds: {start: 1, count: 8}
variants:
  png: [codec.kind=png]
  ido: [codec.kind=ido]
