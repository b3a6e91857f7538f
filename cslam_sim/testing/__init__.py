"""Support shared by the tests and the benchmarks: seeded generators of graphs, grid
pairs and missions whose properties are known, importable from an installed package (so
no script loads another by its file path)."""
