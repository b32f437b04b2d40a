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
  f: -2.014645398
  alpha: 0.818772798
  beta: 0.038190137
  gamma: 0.171131847
  delta: 0.976632367
  eta: 0.0
  tau: 0.989904645
robots:
- id: robot0
  shape: tri
  centroid: [-2.290909, 1.263629]
  rotation_deg: 69.368134
  edge_length_m: 10.896281
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-7.154373, -2.726738]
  - [-3.314935, 7.470696]
  - [3.596582, -0.953071]
- id: robot1
  shape: tri
  centroid: [22.50463, 4.021078]
  rotation_deg: 35.166114
  edge_length_m: 20.407466
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [10.770236, 2.960161]
  - [27.453047, 14.71382]
  - [29.290608, -5.610748]
- id: robot2
  shape: sq
  centroid: [24.680492, 2.337605]
  rotation_deg: 39.801573
  edge_length_m: 1.002693
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [23.974397, 2.401845]
  - [24.744732, 3.0437]
  - [25.386587, 2.273365]
  - [24.616252, 1.63151]
- id: robot3
  shape: hex
  centroid: [22.280755, 11.47695]
  rotation_deg: 20.187141
  edge_length_m: 1.005563
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [21.508342, 12.120794]
  - [22.452133, 12.467801]
  - [23.224546, 11.823957]
  - [23.053168, 10.833106]
  - [22.109376, 10.486099]
  - [21.336963, 11.129943]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number
    of iterations has been exceeded., f_search: -1.302745337, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -2.014645398, refine_points: 1500, refine_maxiter: 60}
