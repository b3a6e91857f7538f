# Side-scan targets: two AUVs with side-scan sonars fly crossing lawnmowers (six 540 m lines
# 100 m apart each, so most objects are seen from two lines of each vehicle) at 10 m altitude
# over a 600 m x 600 m gently sloping sandy bed with sand ripples, 30 targets (boxes and
# boulders, 1-5 m footprint, 0.3-2 m high) and 30 clutter boulders, a new layout for each
# seed. Each vehicle detects landmarks on its straight passes and sends them through the
# 200 bps modem with selective-repeat ARQ; the server (auv1) adds landmark nodes and
# vehicle-landmark factors to its GNC pose graph (docs/sidescan.md).
name: sidescan_targets
seed: 1
duration_s: 2700
terrain:
  kind: mix
  extent_m: [600, 600]
  resolution_m: 0.5
  mean_depth_m: 30
  seabed_backscatter: 0.001            # -30 dB: sand
  components:
    - {kind: plane, slope_deg: 0.5, direction_deg: 20}
    - {kind: ripples, relief_m: 0, wavelength_m: 3, amplitude_m: 0.03, direction_deg: 10}  # crests <= 0.1 m
  objects:
    - {kind: random_field, count: 30, region_m: [20, 580, 20, 580]}            # targets
    - {kind: random_field, count: 30, length_m: [0.2, 0.6], height_m: [0.05, 0.2],
       min_separation_m: 5, region_m: [20, 580, 20, 580]}                     # clutter
vehicles:
  - name: auv1
    plan: {kind: lawnmower, origin: [30, 50], heading_deg: 0, leg_length_m: 540, spacing_m: 100, legs: 6, turn: left}
    speed_mps: 1.5
    altitude_m: 10
    sensors: [{kind: sidescan}]
    dr: {noise_level: 0.005}
  - name: auv2
    plan: {kind: lawnmower, origin: [550, 30], heading_deg: 90, leg_length_m: 540, spacing_m: 100, legs: 6, turn: left}
    speed_mps: 1.5
    altitude_m: 10
    sensors: [{kind: sidescan}]
    dr: {noise_level: 0.005}
comms:
  # a landmark message carries a whole piece's landmarks in one frame: resend it when the
  # 200 bps channel loses it (it loses about a third of frames; without ARQ, 40-57 % of
  # auv2's landmark messages were lost on seeds 2 and 4)
  link: {mode: arq}
server:
  vehicle: auv1
