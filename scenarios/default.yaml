# cslam_sim default scenario: three AUVs survey a 3 km x 3 km synthetic seabed with
# crossing lawnmower patterns for 80 minutes; auv1 is the server. DR noise level 0.05
# (ID(O) paper eq. 22, docs/scenario.md). Codec, channel and server use the documented defaults:
# IDO over a 200 bps protocol channel with p_detection = p_decoding = 0.8, CSMA, link
# mode none, TTT front-end with the GNC-TLS back-end.
name: default
seed: 1
duration_s: 4800
terrain:
  kind: fractal
  extent_m: [3000, 3000]
  resolution_m: 2.0
  mean_depth_m: 150
  relief_m: 80
  corner_wavelength_m: 800
  roughness: 0.15
vehicles:
  - name: auv1
    plan: {kind: lawnmower, origin: [500, 500], heading_deg: 0, leg_length_m: 1600, spacing_m: 150, legs: 5, turn: left}
    speed_mps: 1.5
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv2
    plan: {kind: lawnmower, origin: [700, 2300], heading_deg: -90, leg_length_m: 1600, spacing_m: 150, legs: 5, turn: left}
    speed_mps: 1.5
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv3
    plan: {kind: lawnmower, origin: [2500, 1800], heading_deg: 180, leg_length_m: 1600, spacing_m: 150, legs: 5, turn: left}
    speed_mps: 1.5
    altitude_m: 75
    dr: {noise_level: 0.05}
submaps:
  pings: 200
  resolution_m: 5
codec:
  kind: ido
comms:
  # the clients close submaps on the same ping: a random wait before the first carrier
  # sense keeps their frames from colliding at the server every time. An IDO submap is a
  # ~15 s frame at 200 bps and carrier sense misses 20 % of frames (p_detection 0.8):
  # measured, seed 1, 10 of 46 frames collided with a 20 s window, 2 of 46 with 60 s.
  mac: {kind: csma, initial_backoff_max_s: 60}
server:
  vehicle: auv1
