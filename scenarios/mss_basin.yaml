# MSS in a large walled basin (MSS paper section VII, the submarine basin; Table 1's
# setting C): about 50 m x 30 m inside its walls, 8 m deep, with a row of pillars; an ROV
# mows it at 2 m depth for 20 minutes. The server runs the three methods dr, sota and ssf
# on the same scan-lines (docs/mss.md); metrics.json's methods gives their errors.
name: mss_basin
seed: 1
duration_s: 1200
server:
  frontend: none              # scans are registered by the mss_scan kind itself
  backend: {kind: isam2}      # incremental: a re-registered scan's factor is replaced
terrain:
  kind: plane
  slope_deg: 0.0
  extent_m: [56, 36]
  resolution_m: 0.25
  mean_depth_m: 8.0
  seabed_backscatter: 0.3
  walls:
    - {vertices_m: [[3, 3], [53, 3], [53, 33], [3, 33]], thickness_m: 0.5, backscatter: 0.9}
  objects:
    # a row of pillars, their tops 0.5 m below the surface, unevenly spaced (a row at one
    # pitch correlates as well one pitch away) and off the basin's centre line, so the
    # basin is not symmetric
    - {kind: cylinder, axis: standing, position_m: [9, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [16.5, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [26, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [32, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [43, 20], radius_m: 0.5, height_m: 7.5}
vehicles:
  - name: rov
    plan: {kind: lawnmower, origin: [10, 8], heading_deg: 0, leg_length_m: 36, spacing_m: 4, legs: 6, turn: left}
    speed_mps: 0.18
    turn_rate_deg_s: 10
    depth_m: 2.0
    # the pool runs' DR setting (docs/mss.md)
    dr: {noise_level: 6.0e-4, rate_hz: 20}
    sensors:
      # Table 1, setting C: 30 m range, 4.5 deg steps, full circle (80 lines, 9.98 s a scan)
      - {kind: mss, gamma_min_deg: 0, gamma_max_deg: 360, step_deg: 4.5, max_range_m: 30.0, bins: 300}
