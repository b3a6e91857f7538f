name: v1fixture
seed: 1
duration_s: 900
terrain: {kind: fractal, extent_m: [1200, 1200], mean_depth_m: 100, relief_m: 50, seed: 7}
vehicles:
  - name: a
    plan: {kind: lawnmower, origin: [200, 250], heading_deg: 0, leg_length_m: 700, spacing_m: 150, legs: 3}
    altitude_m: 50
    dr: {noise_level: 0.05}
  - name: b
    plan: {kind: lawnmower, origin: [250, 950], heading_deg: -90, leg_length_m: 700, spacing_m: 150, legs: 3}
    altitude_m: 50
    dr: {noise_level: 0.05}
submaps: {pings: 120, resolution_m: 5, min_final_pings: 60}
comms: {channel: {kind: ideal}}
server: {vehicle: a}
