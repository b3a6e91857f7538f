# Two AUVs over the real Monterey Canyon head DEM (four GeoTIFF tiles shipped as package
# data, mosaicked by their georeferencing; see cslam_sim/data/monterey/PROVENANCE.md).
# The DEM is about 1.9 km x 2.3 km; depths 13-224 m with steep canyon walls.
name: monterey
seed: 1
# 7000 s: both lawnmowers finish (about 7 legs each), so their surveys cross; at 3000 s they
# barely overlapped (7 near submap pairs, no inter-vehicle closure).
duration_s: 7000
terrain:
  kind: grid
  path: package:monterey/*.tif
  resolution_m: 8
vehicles:
  - name: auv1
    plan: {kind: lawnmower, origin: [300, 350], heading_deg: 90, leg_length_m: 1600, spacing_m: 150, legs: 7, turn: right}
    speed_mps: 1.5
    altitude_m: 60
    dr: {noise_level: 0.05}
  - name: auv2
    plan: {kind: lawnmower, origin: [250, 1950], heading_deg: 0, leg_length_m: 1350, spacing_m: 150, legs: 7, turn: right}
    speed_mps: 1.5
    altitude_m: 60
    dr: {noise_level: 0.05}
submaps:
  pings: 300
  resolution_m: 5
comms:
  mac: {kind: csma, initial_backoff_max_s: 60}
server:
  vehicle: auv1
