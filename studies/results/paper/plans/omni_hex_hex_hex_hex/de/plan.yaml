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
sensing: {antenna: omni, gain_dbi: 0.0, sensing_range_m: 9.582588, threshold_dbm: -30.0, theta_min_deg: 15.0}
objective:
  weights: [2.0, 1.0, 1.0, 0.25]
  f: -1.504705912
  alpha: 0.486777464
  beta: 0.068996361
  gamma: 0.350160012
  delta: 0.999949335
  eta: 0.0
  tau: 0.836937476
robots:
- id: robot0
  shape: hex
  centroid: [-3.185124, 2.00002]
  rotation_deg: 18.849568
  edge_length_m: 5.605026
  antenna_offsets_deg: [0.0]
  waypoints:
  - [-7.405622, 5.688342]
  - [-2.101193, 7.499239]
  - [2.119304, 3.810917]
  - [1.035373, -1.688301]
  - [-4.269056, -3.499198]
  - [-8.489553, 0.189123]
- id: robot1
  shape: hex
  centroid: [28.434927, -4.760791]
  rotation_deg: 33.812531
  edge_length_m: 6.756851
  antenna_offsets_deg: [0.0]
  waypoints:
  - [22.371634, -1.778928]
  - [27.98565, 1.981106]
  - [34.048943, -1.000757]
  - [34.498221, -7.742655]
  - [28.884205, -11.502689]
  - [22.820912, -8.520826]
- id: robot2
  shape: hex
  centroid: [24.40817, 3.343232]
  rotation_deg: 48.847634
  edge_length_m: 10.255193
  antenna_offsets_deg: [0.0]
  waypoints:
  - [14.346634, 5.326779]
  - [21.095204, 13.048552]
  - [31.156741, 11.065005]
  - [34.469707, 1.359685]
  - [27.721137, -6.362088]
  - [17.6596, -4.378541]
- id: robot3
  shape: hex
  centroid: [11.225142, 5.000084]
  rotation_deg: 3.812463
  edge_length_m: 9.473311
  antenna_offsets_deg: [0.0]
  waypoints:
  - [5.953469, 12.871111]
  - [15.405815, 13.501001]
  - [20.677488, 5.629973]
  - [16.496815, -2.870943]
  - [7.044469, -3.500833]
  - [1.772796, 4.370195]
seed: 0
search: {method: de, popsize: 64, maxiter: 2000, init: latinhypercube, generations: 2000, candidates: 128064,
  stop: Maximum number of iterations has been exceeded., f_search: -1.504705912, refine_status: not run,
  refine_improved: false, f_final: -1.504705912}
