# Two MSS vehicles in the walled basin of mss_basin.yaml (Table 1's setting C), each
# running synthetic scan formation on board and sending a compact scan message (its latest
# complete scan's strongest returns, about 0.26 kB) through the 200 bps modem every 45 s to
# a dock node that runs the server: it forms the scans again and registers them across the
# two vehicles (docs/mss.md, "Two vehicles"). The ROVs mow the basin crosswise for 20
# minutes; metrics.json's methods give DR's, the vehicles' own and the server's errors.
name: mss_basin_two
seed: 1
duration_s: 1200
server:
  vehicle: dock
  frontend: none              # scans are registered by the mss_onboard kind itself
  backend: {kind: isam2}
comms:
  # two clients: carrier sense with a random first wait (as the default scenario)
  mac: {kind: csma, initial_backoff_max_s: 60}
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
    # the pillars of mss_basin.yaml: unevenly spaced, off the centre line
    - {kind: cylinder, axis: standing, position_m: [9, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [16.5, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [26, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [32, 20], radius_m: 0.5, height_m: 7.5}
    - {kind: cylinder, axis: standing, position_m: [43, 20], radius_m: 0.5, height_m: 7.5}
vehicles:
  - name: dock
    # the server: a node moored by the south-west corner (it creeps along 1 m and back)
    plan: {kind: gantry, points: [[5, 5], [5, 6]], loop: true, laps: 7}
    speed_mps: 0.01
    depth_m: 1.0
    dr: {noise_level: 6.0e-4, rate_hz: 20}
    sensors: []
  - name: rov1
    # east-west legs, as in mss_basin.yaml
    plan: {kind: lawnmower, origin: [10, 8], heading_deg: 0, leg_length_m: 36, spacing_m: 4, legs: 6, turn: left}
    speed_mps: 0.18
    turn_rate_deg_s: 10
    depth_m: 2.0
    dr: {noise_level: 6.0e-4, rate_hz: 20}
    sensors:
      - {kind: mss, gamma_min_deg: 0, gamma_max_deg: 360, step_deg: 4.5, max_range_m: 30.0, bins: 300,
         onboard_ssf: {send_every_s: 45, peaks_per_line: 3, min_intensity: 0.2}}
  - name: rov2
    # north-south legs across rov1's
    plan: {kind: lawnmower, origin: [46, 7], heading_deg: 90, leg_length_m: 22, spacing_m: 4, legs: 8, turn: left}
    speed_mps: 0.18
    turn_rate_deg_s: 10
    depth_m: 3.0
    dr: {noise_level: 6.0e-4, rate_hz: 20}
    sensors:
      - {kind: mss, gamma_min_deg: 0, gamma_max_deg: 360, step_deg: 4.5, max_range_m: 30.0, bins: 300,
         onboard_ssf: {send_every_s: 45, peaks_per_line: 3, min_intensity: 0.2}}
