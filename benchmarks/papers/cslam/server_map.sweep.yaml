# The server's own map per codec (channel ideal), five seeds: server_map.map_error_m
# should order PNG < IDO < ID and IDO < PCA-F < PCA-S (the map the server holds shows
# what each codec costs; the re-navigated map.tif does not).
#   cslam-sim sweep benchmarks/papers/cslam/server_map.sweep.yaml --out results/cslam/server_map --workers 2
scenario: ../../scenarios/default.yaml
seeds: [1, 2, 3, 4, 5]
set: [comms.channel.kind=ideal]
variants:
  png: [codec.kind=png]
  ido: [codec.kind=ido]
  id: [codec.kind=id]
  pca-f: [codec.kind=pca-f]
  pca-s: [codec.kind=pca-s]
