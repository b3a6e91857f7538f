# MSS pool run "rectangles" (MSS paper section VI, Table 2): an exploration pattern of
# rectangles: the outer 2.8 m x 1.2 m lap, then across to the inner 1.8 m x 0.6 m one
# (13.4 m, 268 s), flown by the gantry at 0.05 m/s in a 4 m x 2 m walled tank, the sonar at
# Table 1's setting A. The server runs the three methods dr, sota and ssf on the same scan-lines (docs/mss.md);
# metrics.json's methods gives their errors.
name: mss_pool_rectangles
seed: 1
duration_s: 600
server:
  frontend: none              # scans are registered by the mss_scan kind itself
  backend: {kind: isam2}      # incremental: a re-registered scan's factor is replaced
terrain:
  # the tank: 4 m x 2 m inside its walls (local frame: the terrain's south-west corner),
  # 1.5 m of water over a flat floor; three small objects near the walls break its
  # 180-degree symmetry, away from every trajectory
  kind: plane
  slope_deg: 0.0
  extent_m: [4.6, 2.6]
  resolution_m: 0.05
  mean_depth_m: 1.5
  seabed_backscatter: 0.3
  walls:
    - {vertices_m: [[0.25, 0.25], [4.35, 0.25], [4.35, 2.35], [0.25, 2.35]], thickness_m: 0.1, backscatter: 0.9}
  objects:
    - {kind: cylinder, axis: standing, position_m: [0.55, 2.05], radius_m: 0.08, height_m: 1.2, backscatter: 0.8}
    - {kind: box, position_m: [4.0, 0.5], length_m: 0.4, width_m: 0.25, height_m: 0.9, heading_deg: 30, backscatter: 0.8}
    - {kind: cylinder, axis: standing, position_m: [2.9, 2.15], radius_m: 0.1, height_m: 1.0, backscatter: 0.7}
vehicles:
  - name: rov
    # the sensors ride the pool's CNC gantry: constant heading, sharp corners
    plan: {kind: gantry, heading_deg: 0,
           points: [[0.9, 0.7], [3.7, 0.7], [3.7, 1.9], [0.9, 1.9], [0.9, 0.7], [1.4, 1.0], [3.2, 1.0], [3.2, 1.6], [1.4, 1.6], [1.4, 1.0]]}
    speed_mps: 0.05
    depth_m: 0.75
    # one DR setting for every pool run and the basin, fixed before any method is scored
    # (docs/mss.md; results/mss/dr.md)
    dr: {noise_level: 6.0e-4, rate_hz: 20}
    sensors:
      # Table 1, setting A: 3 m range, 0.9 deg steps, full circle (400 lines, 19.9 s a scan)
      - {kind: mss, gamma_min_deg: 0, gamma_max_deg: 360, step_deg: 0.9, max_range_m: 3.0, bins: 200}
