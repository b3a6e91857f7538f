# A 4-hour, three-AUV mission for the front-end scaling benchmark
# (python benchmarks/speed/frontend_scaling.py).
name: long
seed: 1
duration_s: 14400
terrain: {kind: fractal, extent_m: [4200, 4200], mean_depth_m: 150, relief_m: 60}
vehicles:
  - name: auv1
    plan: {kind: lawnmower, origin: [400, 400], heading_deg: 0, leg_length_m: 2200, spacing_m: 180, legs: 9, turn: left}
    altitude_m: 75
  - name: auv2
    plan: {kind: lawnmower, origin: [700, 3800], heading_deg: -90, leg_length_m: 2200, spacing_m: 180, legs: 9, turn: left}
    altitude_m: 75
  - name: auv3
    plan: {kind: lawnmower, origin: [3800, 3600], heading_deg: 180, leg_length_m: 2200, spacing_m: 180, legs: 9, turn: left}
    altitude_m: 75
submaps: {pings: 200, resolution_m: 5}
comms: {channel: {kind: ideal}}
