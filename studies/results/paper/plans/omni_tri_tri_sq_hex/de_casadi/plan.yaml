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
  f: -1.634987425
  alpha: 0.627756056
  beta: 0.022282029
  gamma: 0.151850262
  delta: 0.999628322
  eta: 0.0
  tau: 0.779606318
robots:
- id: robot0
  shape: tri
  centroid: [7.641846, 7.892966]
  rotation_deg: 75.027622
  edge_length_m: 8.298557
  antenna_offsets_deg: [0.0]
  waypoints:
  - [4.255608, 4.503461]
  - [6.399568, 12.520286]
  - [12.270361, 6.65515]
- id: robot1
  shape: tri
  centroid: [28.452999, -8.112625]
  rotation_deg: 74.306714
  edge_length_m: 8.298579
  antenna_offsets_deg: [0.0]
  waypoints:
  - [25.024373, -11.459265]
  - [27.269036, -3.470028]
  - [33.065586, -9.408582]
- id: robot2
  shape: sq
  centroid: [22.730133, 4.480984]
  rotation_deg: 29.303566
  edge_length_m: 17.294963
  antenna_offsets_deg: [0.0]
  waypoints:
  - [10.956798, 7.789529]
  - [26.038677, 16.254319]
  - [34.503467, 1.17244]
  - [19.421588, -7.29235]
- id: robot3
  shape: hex
  centroid: [-2.156225, 1.999696]
  rotation_deg: 0.023651
  edge_length_m: 6.347184
  antenna_offsets_deg: [0.0]
  waypoints:
  - [-5.332086, 7.495208]
  - [1.015098, 7.497828]
  - [4.190959, 2.002316]
  - [1.019636, -3.495817]
  - [-5.327548, -3.498437]
  - [-8.503409, 1.997076]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 2000, init: latinhypercube, generations: 2000, candidates: 128064,
  stop: Maximum number of iterations has been exceeded., f_search: -1.634987425, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: false, f_final: -1.634987425, refine_points: 1500, refine_maxiter: 60}
