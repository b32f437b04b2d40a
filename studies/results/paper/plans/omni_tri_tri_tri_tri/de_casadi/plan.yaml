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
  f: -1.401630066
  alpha: 0.511772703
  beta: 0.015581792
  gamma: 0.143666461
  delta: 0.999999962
  eta: 0.0
  tau: 0.655439164
robots:
- id: robot0
  shape: tri
  centroid: [23.161905, 5.050132]
  rotation_deg: 17.428584
  edge_length_m: 8.298764
  antenna_offsets_deg: [0.0]
  waypoints:
  - [18.485481, 6.092987]
  - [26.403257, 8.578607]
  - [24.596978, 0.478801]
- id: robot1
  shape: tri
  centroid: [0.967371, 2.09153]
  rotation_deg: 112.808234
  edge_length_m: 8.298764
  antenna_offsets_deg: [0.0]
  waypoints:
  - [0.367546, -2.662069]
  - [-2.849454, 4.987794]
  - [5.384021, 3.948866]
- id: robot2
  shape: tri
  centroid: [28.492104, -4.915094]
  rotation_deg: 82.808231
  edge_length_m: 8.298764
  antenna_offsets_deg: [0.0]
  waypoints:
  - [25.595841, -8.731919]
  - [26.634769, -0.498444]
  - [33.245703, -5.51492]
- id: robot3
  shape: tri
  centroid: [11.505108, 7.841651]
  rotation_deg: 47.428581
  edge_length_m: 8.298764
  antenna_offsets_deg: [0.0]
  waypoints:
  - [6.933778, 6.406578]
  - [12.547964, 12.518076]
  - [15.033583, 4.600299]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 2000, init: latinhypercube, generations: 1152, candidates: 73792,
  stop: 'stopped: no improvement over 150 generations', f_search: -1.401630066, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: false, f_final: -1.401630066, refine_points: 1500, refine_maxiter: 60}
