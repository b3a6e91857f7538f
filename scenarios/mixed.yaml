# Mixed sonars, one graph: two MBES AUVs and a third AUV carrying an MBES and a side-scan
# survey a 600 m x 600 m hilly seabed with objects. The multibeams (30 m altitude) map a
# patch in the south with crossing lawnmowers; auv3 (10 m altitude) surveys the whole area
# from the north in lines 60 m apart, so its side-scan sees most objects from two or three
# lines, and only its last two lines cross the multibeams' patch: its narrow MBES swath
# makes no loop closures between its own lines. All three send their bathymetric submaps
# (ID(O) over the 200 bps modem); auv3 also sends its side-scan landmarks through the same
# modem. The server (auv1) closes MBES loops and adds landmark nodes and vehicle-landmark
# factors to one GNC pose graph (docs/sidescan.md, "Scenarios"). Its ablation:
# --set server.discard_products=[landmarks] (same traffic, landmarks dropped on receipt).
name: mixed
seed: 1
duration_s: 3300  # auv3's eight lines take 3130 s
terrain:
  # hills for the multibeams (two crossing sine swells and a meandering canyon), smooth at
  # the scale of the side-scan's objects (sand ripples under 0.1 m), so its landmarks are
  # the objects rather than the seabed's own relief
  kind: mix
  extent_m: [600, 600]
  resolution_m: 0.5
  mean_depth_m: 60
  seabed_backscatter: 0.003
  components:
    - {kind: sine, amplitude_m: 3, wavelength_m: 120, direction_deg: 30}
    - {kind: sine, amplitude_m: 2, wavelength_m: 90, direction_deg: 110}
    - {kind: canyon, relief_m: 0, width_m: 150, depth_m: 15, direction_deg: 60, meander_amplitude_m: 80, meander_wavelength_m: 500}
    - {kind: ripples, relief_m: 0, wavelength_m: 3, amplitude_m: 0.03, direction_deg: 10}
  objects:
    - {kind: random_field, count: 60, region_m: [20, 580, 20, 580]}            # targets
    - {kind: random_field, count: 20, length_m: [0.2, 0.6], height_m: [0.05, 0.2],
       min_separation_m: 5, region_m: [20, 580, 20, 580]}                     # clutter
vehicles:
  - name: auv1
    plan: {kind: lawnmower, origin: [60, 40], heading_deg: 0, leg_length_m: 480, spacing_m: 50, legs: 4, turn: left}
    speed_mps: 1.5
    altitude_m: 30
    dr: {noise_level: 0.01}
  - name: auv2
    plan: {kind: lawnmower, origin: [540, 20], heading_deg: 90, leg_length_m: 200, spacing_m: 60, legs: 8, turn: left}
    speed_mps: 1.5
    altitude_m: 30
    dr: {noise_level: 0.01}
  - name: auv3
    plan: {kind: lawnmower, origin: [30, 570], heading_deg: 0, leg_length_m: 540, spacing_m: 60, legs: 8, turn: right}
    speed_mps: 1.5
    altitude_m: 10
    # relief_sigma_m: the hills put the seabed under a target 3.4-3.9 m (RMS) above or
    # below the seabed under auv3, which the flat-bed slant-to-ground conversion cannot
    # see (its landmarks' across-track errors: 1.1-1.3 m RMS); 4 m makes their covariance
    # cover that (docs/sidescan.md, Landmarks; results/sidescan/mixed_layout.md)
    sensors: [{kind: mbes}, {kind: sidescan, relief_sigma_m: 4}]
    dr: {noise_level: 0.01}
submaps:
  pings: 200
  resolution_m: 2
comms:
  # a 20 s initial backoff (60 s in the other CSMA scenarios): auv3's stop-and-wait link then
  # delivers 31-56 of its landmarks instead of 24-43, at 4-20 collisions in 101-126 data
  # frames instead of 2-6 in 87-107 (results/sidescan/mixed_layout.md)
  mac: {kind: csma, initial_backoff_max_s: 20}
  # a landmark message carries a whole piece's landmarks in one frame: resend what the
  # 200 bps channel loses; landmark messages also go ahead of queued submaps (their
  # product's link priority), but a submap lets at most one landmark message pass it, then
  # goes, since each ARQ message takes a minute or more on this lossy channel and strict
  # priority held auv3's submaps back (docs/comms.md, link priorities; docs/sidescan.md)
  link: {mode: arq, max_overtakes: 1}
server:
  vehicle: auv1
