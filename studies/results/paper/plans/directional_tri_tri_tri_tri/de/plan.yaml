version: 1
generator: {package: emitter-patrol, version: 0.1.0}
map:
  boundary:
  - [-9.0, -4.0]
  - [17.0, -4.0]
  - [17.0, -10.0]
  - [23.0, -12.0]
  - [29.0, -12.0]
  - [35.0, -9.0]
  - [35.0, 12.0]
  - [29.0, 12.0]
  - [29.0, 22.0]
  - [21.0, 22.0]
  - [21.0, 14.0]
  - [3.0, 14.0]
  - [3.0, 8.0]
  - [-9.0, 8.0]
  obstacles: []
  geo_origin: {lat: 51.4545, lon: -2.5879, alt: 10.0, yaw_deg: 0.0}
sensing: {antenna: directional, gain_dbi: 8.0, sensing_range_m: 24.070372, threshold_dbm: -30.0, theta_min_deg: 15.0}
objective:
  weights: [2.0, 1.0, 1.0, 0.25]
  f: 99.116885306
  alpha: 0.719168236
  beta: 0.252723849
  gamma: 0.207739813
  delta: 0.614459134
  eta: 100.663852525
  tau: 0.926908049
robots:
- id: robot0
  shape: tri
  centroid: [26.485302, 4.424299]
  rotation_deg: 63.749065
  edge_length_m: 16.717652
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [18.459919, -0.937901]
  - [25.854192, 14.055585]
  - [35.141795, 0.155213]
- id: robot1
  shape: tri
  centroid: [10.112838, 5.825689]
  rotation_deg: 60.145997
  edge_length_m: 9.973653
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [5.133364, 2.933846]
  - [10.098165, 11.583961]
  - [15.106984, 2.95926]
- id: robot2
  shape: tri
  centroid: [30.203402, 5.228103]
  rotation_deg: 22.476998
  edge_length_m: 7.649788
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [25.824811, 5.806344]
  - [32.893468, 8.730954]
  - [31.891926, 1.147012]
- id: robot3
  shape: tri
  centroid: [8.447536, 5.853962]
  rotation_deg: 26.016248
  edge_length_m: 5.136876
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [5.488925, 6.060005]
  - [10.10528, 8.313172]
  - [9.748402, 3.188708]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number of
    iterations has been exceeded., f_search: 99.116885306, refine_status: not run, refine_improved: false,
  f_final: 99.116885306}
