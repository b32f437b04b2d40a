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
  f: -2.037980102
  alpha: 0.806647862
  beta: 0.011198787
  gamma: 0.188141902
  delta: 0.990965048
  eta: 0.0
  tau: 0.994789765
robots:
- id: robot0
  shape: tri
  centroid: [5.295512, 3.180709]
  rotation_deg: 9.527292
  edge_length_m: 1.001263
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [4.753944, 3.382898]
  - [5.741397, 3.548625]
  - [5.391194, 2.610603]
- id: robot1
  shape: tri
  centroid: [-3.155896, 2.441141]
  rotation_deg: 100.045561
  edge_length_m: 10.632046
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-5.25077, -3.328749]
  - [-7.105331, 7.140301]
  - [2.888413, 3.511873]
- id: robot2
  shape: tri
  centroid: [23.016567, 3.255416]
  rotation_deg: 33.792444
  edge_length_m: 20.827956
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [11.017873, 2.460053]
  - [28.327109, 14.044271]
  - [29.704718, -6.738076]
- id: robot3
  shape: tri
  centroid: [25.813541, 0.021118]
  rotation_deg: 4.04315
  edge_length_m: 1.006062
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [25.291284, 0.275353]
  - [26.294843, 0.346288]
  - [25.854495, -0.558287]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256,
  stop: Maximum number of iterations has been exceeded., f_search: -1.772627694, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -2.037980102, refine_points: 1500, refine_maxiter: 60}
