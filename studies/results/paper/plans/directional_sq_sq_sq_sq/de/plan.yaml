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
  f: -0.882528656
  alpha: 0.293808049
  beta: 0.361607221
  gamma: 0.534405947
  delta: 0.48845533
  eta: 0.0
  tau: 0.828213996
robots:
- id: robot0
  shape: sq
  centroid: [22.677358, 1.85406]
  rotation_deg: 3.55128
  edge_length_m: 1.810871
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [21.717577, 2.701673]
  - [23.52497, 2.813841]
  - [23.637139, 1.006447]
  - [21.829745, 0.894279]
- id: robot1
  shape: sq
  centroid: [26.760597, 0.680816]
  rotation_deg: 50.050349
  edge_length_m: 3.126705
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [24.558265, 0.486187]
  - [26.565967, 2.883147]
  - [28.962928, 0.875445]
  - [26.955226, -1.521515]
- id: robot2
  shape: sq
  centroid: [21.82004, 2.029522]
  rotation_deg: 57.481141
  edge_length_m: 4.505468
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [18.709484, 1.341002]
  - [21.13152, 5.140078]
  - [24.930596, 2.718041]
  - [22.50856, -1.081034]
- id: robot3
  shape: sq
  centroid: [20.779568, 5.602104]
  rotation_deg: 62.017739
  edge_length_m: 3.320939
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [18.53413, 4.914844]
  - [20.092309, 7.847542]
  - [23.025007, 6.289364]
  - [21.466828, 3.356666]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number of
    iterations has been exceeded., f_search: -0.882528656, refine_status: not run, refine_improved: false,
  f_final: -0.882528656}
