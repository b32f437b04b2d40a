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
  f: -2.107199327
  alpha: 0.891018066
  beta: 0.031596223
  gamma: 0.108622673
  delta: 0.992546977
  eta: 0.0
  tau: 0.999640739
robots:
- id: robot0
  shape: hex
  centroid: [1.266318, 2.0]
  rotation_deg: 58.320938
  edge_length_m: 6.225016
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [-4.956025, 2.182399]
  - [-1.686891, 7.479907]
  - [4.535452, 7.297508]
  - [7.488661, 1.817601]
  - [4.219528, -3.479907]
  - [-2.002815, -3.297508]
- id: robot1
  shape: hex
  centroid: [19.334892, -8.827435]
  rotation_deg: 28.045193
  edge_length_m: 1.0
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [18.486426, -8.298184]
  - [19.369003, -7.828016]
  - [20.217469, -8.357267]
  - [20.183358, -9.356685]
  - [19.300781, -9.826853]
  - [18.452315, -9.297603]
- id: robot2
  shape: hex
  centroid: [12.112506, 4.350938]
  rotation_deg: 45.812076
  edge_length_m: 1.0
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [11.143009, 4.596041]
  - [11.840023, 5.313098]
  - [12.80952, 5.067995]
  - [13.082003, 4.105835]
  - [12.384989, 3.388777]
  - [11.415492, 3.63388]
- id: robot3
  shape: hex
  centroid: [25.743629, 4.017472]
  rotation_deg: 15.994543
  edge_length_m: 8.31961
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [19.759553, 9.797328]
  - [27.757093, 12.089762]
  - [33.741169, 6.309905]
  - [31.727705, -1.762385]
  - [23.730164, -4.054819]
  - [17.746088, 1.725038]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256,
  stop: Maximum number of iterations has been exceeded., f_search: -1.886322309, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -2.107199327, refine_points: 1500, refine_maxiter: 60}
