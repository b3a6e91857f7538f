- run_id: id_seed1
  variant: id
  seed: 1
  grid: {}
- run_id: id_seed2
  variant: id
  seed: 2
  grid: {}
- run_id: id_seed3
  variant: id
  seed: 3
  grid: {}
- run_id: id_seed4
  variant: id
  seed: 4
  grid: {}
- run_id: id_seed5
  variant: id
  seed: 5
  grid: {}
- run_id: pca-f_seed1
  variant: pca-f
  seed: 1
  grid: {}
- run_id: pca-f_seed2
  variant: pca-f
  seed: 2
  grid: {}
- run_id: pca-f_seed3
  variant: pca-f
  seed: 3
  grid: {}
- run_id: pca-f_seed4
  variant: pca-f
  seed: 4
  grid: {}
- run_id: pca-f_seed5
  variant: pca-f
  seed: 5
  grid: {}
- run_id: pca-s_seed1
  variant: pca-s
  seed: 1
  grid: {}
- run_id: pca-s_seed2
  variant: pca-s
  seed: 2
  grid: {}
- run_id: pca-s_seed3
  variant: pca-s
  seed: 3
  grid: {}
- run_id: pca-s_seed4
  variant: pca-s
  seed: 4
  grid: {}
- run_id: pca-s_seed5
  variant: pca-s
  seed: 5
  grid: {}
- run_id: sgp-50_seed1
  variant: sgp-50
  seed: 1
  grid: {}
- run_id: sgp-50_seed2
  variant: sgp-50
  seed: 2
  grid: {}
- run_id: sgp-50_seed3
  variant: sgp-50
  seed: 3
  grid: {}
- run_id: sgp-50_seed4
  variant: sgp-50
  seed: 4
  grid: {}
- run_id: sgp-50_seed5
  variant: sgp-50
  seed: 5
  grid: {}
