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
  f: -1.733974841
  alpha: 0.699658033
  beta: 0.028835064
  gamma: 0.114197682
  delta: 0.99718463
  eta: 0.0
  tau: 0.813855715
robots:
- id: robot0
  shape: sq
  centroid: [24.760621, 7.663679]
  rotation_deg: 46.505344
  edge_length_m: 11.127254
  antenna_offsets_deg: [0.0]
  waypoints:
  - [16.89518, 7.456981]
  - [24.553923, 15.52912]
  - [32.626062, 7.870377]
  - [24.967319, -0.201762]
- id: robot1
  shape: sq
  centroid: [12.000229, 5.000052]
  rotation_deg: 0.000199
  edge_length_m: 16.999528
  antenna_offsets_deg: [0.0]
  waypoints:
  - [3.500435, 13.499787]
  - [20.499963, 13.499846]
  - [20.500022, -3.499682]
  - [3.500494, -3.499741]
- id: robot2
  shape: sq
  centroid: [-1.998863, 1.999974]
  rotation_deg: 0.00082
  edge_length_m: 10.998695
  antenna_offsets_deg: [0.0]
  waypoints:
  - [-7.498289, 7.499243]
  - [3.500407, 7.499401]
  - [3.500564, -3.499295]
  - [-7.498132, -3.499452]
- id: robot3
  shape: sq
  centroid: [26.907088, -3.908439]
  rotation_deg: 43.475595
  edge_length_m: 10.739551
  antenna_offsets_deg: [0.0]
  waypoints:
  - [19.315767, -3.706418]
  - [27.10911, 3.682882]
  - [34.498409, -4.110461]
  - [26.705067, -11.499761]
seed: 0
search: {method: de, popsize: 64, maxiter: 2000, init: latinhypercube, generations: 2000, candidates: 128064,
  stop: Maximum number of iterations has been exceeded., f_search: -1.733974841, refine_status: not run,
  refine_improved: false, f_final: -1.733974841}
