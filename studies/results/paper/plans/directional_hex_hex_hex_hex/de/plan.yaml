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
  f: -1.886322309
  alpha: 0.828341301
  beta: 0.055462376
  gamma: 0.16112451
  delta: 0.495910288
  eta: 0.0
  tau: 0.989465811
robots:
- id: robot0
  shape: hex
  centroid: [-0.212072, 2.521782]
  rotation_deg: 52.709505
  edge_length_m: 4.293674
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [-4.471033, 3.066649]
  - [-1.869684, 6.482584]
  - [2.389278, 5.937717]
  - [4.046889, 1.976914]
  - [1.44554, -1.439021]
  - [-2.813422, -0.894153]
- id: robot1
  shape: hex
  centroid: [20.075605, -7.303076]
  rotation_deg: 20.562047
  edge_length_m: 1.309066
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [19.064596, -6.471502]
  - [20.290264, -6.01173]
  - [21.301273, -6.843304]
  - [21.086613, -8.13465]
  - [19.860945, -8.594422]
  - [18.849936, -7.762848]
- id: robot2
  shape: hex
  centroid: [11.534056, 4.093987]
  rotation_deg: 21.732049
  edge_length_m: 2.182243
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [9.820727, 5.445537]
  - [11.847869, 6.253548]
  - [13.561198, 4.901998]
  - [13.247385, 2.742436]
  - [11.220244, 1.934425]
  - [9.506915, 3.285975]
- id: robot3
  shape: hex
  centroid: [24.272362, 3.998364]
  rotation_deg: 21.127561
  edge_length_m: 8.104537
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [17.962615, 9.084679]
  - [25.522366, 12.005923]
  - [31.832114, 6.919608]
  - [30.58211, -1.087951]
  - [23.022358, -4.009195]
  - [16.71261, 1.07712]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256, stop: Maximum
    number of iterations has been exceeded., f_search: -1.886322309, refine_status: not run, refine_improved: false,
  f_final: -1.886322309}
