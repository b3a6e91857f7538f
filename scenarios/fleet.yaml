# cslam_sim fleet scenario: ten AUVs survey a 4.6 km x 4.6 km synthetic seabed (21.2 km^2,
# diagonal 6.5 km, inside the channel's 8 km comm_range_m) for 24 hours with crossing
# lawnmowers, five east-west and five north-south, their lines interleaved. A hub vehicle
# circles the centre without sensors and runs the server: every AUV is a client, ten
# clients each sending one IDO submap (~370 bytes) every 200 s over the 200 bps channel.
# The MAC is a TDMA schedule sized to the fleet (docs/comms.md#choosing-a-mac): one slot
# per client, each as long as the largest frame (max_frame_bytes below), guards from the
# largest client-to-hub distance the plans allow.
# CI-sized check: the first two hours, `cslam-sim run scenarios/fleet.yaml --set duration_s=7200`.
# The server's back-end runs the bounded solve schedule (docs/backend.md, "Solve schedule"):
# a full GNC when the graph has grown by 20 % and at the end, in between a warm-started LM
# with the GNC weights frozen over the region the new factors move ("The local step"); a
# new closure that ends that step outside its gate is judged by a GNC over the same region
# before any full GNC ("Local escalations").
# Measured on the 2-hour version, seeds 1 and 2 (results/backend/bounded_schedule.md): the
# same closures accepted as with a full GNC after every closure, 16 and 19 full solves
# instead of 137 and 153, ATE 13.74 -> 13.79 m and 7.96 -> 8.24 m, CBEE within 0.01 m
# (with the local escalations: 16 and 18 full solves, ATE 14.04 and 8.23 m). On the
# 24-hour mission the local step accepts and rejects the same closures as a whole-graph LM
# step (ATE 11.31 m both), and the back-end takes 131 s instead of 614 s
# (results/scale/fleet24_local_escalation.md).
name: fleet
seed: 1
duration_s: 86400
terrain:
  kind: fractal
  extent_m: [4600, 4600]
  resolution_m: 2.0
  mean_depth_m: 150
  relief_m: 80
  corner_wavelength_m: 800
  roughness: 0.15
vehicles:
  - name: hub
    plan: {kind: circle, center: [2300, 2300], radius_m: 100, laps: 210}
    speed_mps: 1.5
    altitude_m: 75
    dr: {noise_level: 0.05}
    sensors: []
  # east-west lines, 140 m apart per vehicle, interleaved 28 m between vehicles
  - name: auv01
    plan: {kind: lawnmower, origin: [250, 250], heading_deg: 0, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: left}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv02
    plan: {kind: lawnmower, origin: [4350, 4338], heading_deg: 180, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: left}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv03
    plan: {kind: lawnmower, origin: [4350, 306], heading_deg: 180, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: right}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv04
    plan: {kind: lawnmower, origin: [250, 4394], heading_deg: 0, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: right}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv05
    plan: {kind: lawnmower, origin: [250, 362], heading_deg: 0, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: left}
    altitude_m: 75
    dr: {noise_level: 0.05}
  # north-south lines, the same pattern turned by 90 degrees
  - name: auv06
    plan: {kind: lawnmower, origin: [4350, 250], heading_deg: 90, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: left}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv07
    plan: {kind: lawnmower, origin: [262, 4350], heading_deg: -90, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: left}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv08
    plan: {kind: lawnmower, origin: [318, 250], heading_deg: 90, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: right}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv09
    plan: {kind: lawnmower, origin: [4294, 4350], heading_deg: -90, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: right}
    altitude_m: 75
    dr: {noise_level: 0.05}
  - name: auv10
    plan: {kind: lawnmower, origin: [4406, 250], heading_deg: 90, leg_length_m: 4100, spacing_m: 140, legs: 30, turn: left}
    altitude_m: 75
    dr: {noise_level: 0.05}
submaps:
  pings: 200
  # 6 m cells keep most IDO submaps within one 372-byte frame (results/comms/fleet_mac.md)
  resolution_m: 6
codec:
  kind: ido
  # and the byte budget keeps every one within it (docs/ido.md, "A byte budget for the
  # modem"): 372 - 8 modem header - 8 link header - 44 navigation header. Over it, a submap
  # sends the orientations of its worst-restored blocks only (ID(O)-N) instead of taking
  # a second frame a whole TDMA cycle later.
  max_bytes: 312
comms:
  modem:
    # the largest frame on air (headers included): the slot the TDMA cycle gives each client
    max_frame_bytes: 372
  # one slot per client, guards from the farthest client-to-hub distance the plans allow
  mac: {kind: tdma, slots: auto, max_range_m: auto}
server:
  vehicle: hub
  backend: {schedule: bounded, bounded: {step: local, escalation: local}}
