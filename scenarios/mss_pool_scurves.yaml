# MSS pool run "scurves" (MSS paper section VI, Table 2): S-curves along the tank and
# back, twice (two sine periods of 0.55 m amplitude; 21.9 m, 439 s), flown by the gantry
# at 0.05 m/s in a 4 m x 2 m walled tank, the sonar at Table 1's setting A. The server
# runs the three methods dr, sota and ssf on the same scan-lines (docs/mss.md);
# metrics.json's methods gives their errors.
name: mss_pool_scurves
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
    plan: {kind: gantry, heading_deg: 0, laps: 2,
           points: [[0.800, 1.300], [0.900, 1.524], [1.000, 1.709], [1.100, 1.823], [1.200, 1.847], [1.300, 1.776], [1.400, 1.623], [1.500, 1.414], [1.600, 1.186], [1.700, 0.977], [1.800, 0.824], [1.900, 0.753], [2.000, 0.777], [2.100, 0.891], [2.200, 1.076], [2.300, 1.300], [2.400, 1.524], [2.500, 1.709], [2.600, 1.823], [2.700, 1.847], [2.800, 1.776], [2.900, 1.623], [3.000, 1.414], [3.100, 1.186], [3.200, 0.977], [3.300, 0.824], [3.400, 0.753], [3.500, 0.777], [3.600, 0.891], [3.700, 1.076], [3.800, 1.300], [3.700, 1.076], [3.600, 0.891], [3.500, 0.777], [3.400, 0.753], [3.300, 0.824], [3.200, 0.977], [3.100, 1.186], [3.000, 1.414], [2.900, 1.623], [2.800, 1.776], [2.700, 1.847], [2.600, 1.823], [2.500, 1.709], [2.400, 1.524], [2.300, 1.300], [2.200, 1.076], [2.100, 0.891], [2.000, 0.777], [1.900, 0.753], [1.800, 0.824], [1.700, 0.977], [1.600, 1.186], [1.500, 1.414], [1.400, 1.623], [1.300, 1.776], [1.200, 1.847], [1.100, 1.823], [1.000, 1.709], [0.900, 1.524], [0.800, 1.300]]}
    speed_mps: 0.05
    depth_m: 0.75
    # one DR setting for every pool run and the basin, fixed before any method is scored
    # (docs/mss.md; results/mss/dr.md)
    dr: {noise_level: 6.0e-4, rate_hz: 20}
    sensors:
      # Table 1, setting A: 3 m range, 0.9 deg steps, full circle (400 lines, 19.9 s a scan)
      - {kind: mss, gamma_min_deg: 0, gamma_max_deg: 360, step_deg: 0.9, max_range_m: 3.0, bins: 200}
