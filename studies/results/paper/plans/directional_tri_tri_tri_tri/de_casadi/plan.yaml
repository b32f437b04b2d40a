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
  f: 97.971994217
  alpha: 0.857928071
  beta: 0.069630152
  gamma: 0.142071929
  delta: 0.987320956
  eta: 100.007122375
  tau: 1.0
robots:
- id: robot0
  shape: tri
  centroid: [25.416444, 2.497447]
  rotation_deg: 58.794885
  edge_length_m: 18.344301
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [16.134948, -2.604019]
  - [25.639192, 13.086192]
  - [34.475191, -2.989831]
- id: robot1
  shape: tri
  centroid: [4.492721, 2.166057]
  rotation_deg: 52.517622
  edge_length_m: 14.956355
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-3.484013, -1.140889]
  - [5.617189, 10.727585]
  - [11.344988, -3.088524]
- id: robot2
  shape: tri
  centroid: [24.974063, 2.336824]
  rotation_deg: 27.941277
  edge_length_m: 1.074108
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [24.354327, 2.359101]
  - [25.303224, 2.862392]
  - [25.264638, 1.788978]
- id: robot3
  shape: tri
  centroid: [11.667694, 5.789803]
  rotation_deg: 23.394924
  edge_length_m: 1.022034
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [11.081538, 5.857676]
  - [12.019551, 6.263492]
  - [11.901992, 5.248241]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number
    of iterations has been exceeded., f_search: 99.116885306, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: 97.971994217, refine_points: 1500, refine_maxiter: 60}
