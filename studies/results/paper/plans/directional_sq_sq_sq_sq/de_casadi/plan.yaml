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
  f: -1.962146548
  alpha: 0.751206859
  beta: 0.016481026
  gamma: 0.24876484
  delta: 0.909796062
  eta: 0.0
  tau: 0.999971699
robots:
- id: robot0
  shape: sq
  centroid: [-6.147162, 5.192755]
  rotation_deg: 13.424632
  edge_length_m: 1.581305
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [-7.099774, 5.778241]
  - [-5.561675, 6.145366]
  - [-5.19455, 4.607268]
  - [-6.732648, 4.240143]
- id: robot1
  shape: sq
  centroid: [27.939238, -6.992493]
  rotation_deg: 0.845233
  edge_length_m: 5.398223
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [25.200604, -4.333491]
  - [30.59824, -4.253859]
  - [30.677872, -9.651495]
  - [25.280236, -9.731127]
- id: robot2
  shape: sq
  centroid: [23.230455, 2.408848]
  rotation_deg: 48.484135
  edge_length_m: 1.133445
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [22.430469, 2.360141]
  - [23.181748, 3.208833]
  - [24.03044, 2.457555]
  - [23.279161, 1.608862]
- id: robot3
  shape: sq
  centroid: [7.891425, 4.192737]
  rotation_deg: 51.076195
  edge_length_m: 10.68362
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [0.379406, 3.393091]
  - [7.091778, 11.704756]
  - [15.403444, 4.992384]
  - [8.691072, -3.319282]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256,
  stop: Maximum number of iterations has been exceeded., f_search: -1.806709177, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -1.962146548, refine_points: 1500, refine_maxiter: 60}
