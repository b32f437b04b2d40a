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
  f: -1.302745337
  alpha: 0.461921009
  beta: 0.169925886
  gamma: 0.390116551
  delta: 0.634850622
  eta: 0.0
  tau: 0.852037559
robots:
- id: robot0
  shape: tri
  centroid: [5.14323, 3.583337]
  rotation_deg: 16.663006
  edge_length_m: 3.996261
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [2.898213, 4.115568]
  - [6.726663, 5.261464]
  - [5.804813, 1.372981]
- id: robot1
  shape: tri
  centroid: [25.177569, 4.37825]
  rotation_deg: 38.158592
  edge_length_m: 12.120636
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [18.250542, 3.38516]
  - [27.781042, 10.873777]
  - [29.501124, -1.124187]
- id: robot2
  shape: sq
  centroid: [27.361042, 4.137472]
  rotation_deg: 54.888449
  edge_length_m: 2.320249
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [25.744752, 3.85572]
  - [27.07929, 5.753762]
  - [28.977332, 4.419224]
  - [27.642794, 2.521182]
- id: robot3
  shape: hex
  centroid: [27.882958, 7.46551]
  rotation_deg: 29.118236
  edge_length_m: 2.094475
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [26.08542, 8.540537]
  - [27.91519, 9.559737]
  - [29.712728, 8.484709]
  - [29.680496, 6.390482]
  - [27.850726, 5.371283]
  - [26.053188, 6.44631]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number of
    iterations has been exceeded., f_search: -1.302745337, refine_status: not run, refine_improved: false,
  f_final: -1.302745337}
