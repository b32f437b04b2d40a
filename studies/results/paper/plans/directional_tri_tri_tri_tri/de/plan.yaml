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
  f: -1.772627694
  alpha: 0.60008248
  beta: 0.005492693
  gamma: 0.352669023
  delta: 0.901145622
  eta: 0.0
  tau: 0.952751502
robots:
- id: robot0
  shape: tri
  centroid: [3.049719, -2.209474]
  rotation_deg: 110.637135
  edge_length_m: 1.332595
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [2.924552, -2.968598]
  - [2.454881, -1.721514]
  - [3.769723, -1.938309]
- id: robot1
  shape: tri
  centroid: [-5.854968, 2.339655]
  rotation_deg: 40.494776
  edge_length_m: 3.739751
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-7.977995, 1.946376]
  - [-5.134044, 4.374891]
  - [-4.452864, 0.6977]
- id: robot2
  shape: tri
  centroid: [21.740687, 2.781881]
  rotation_deg: 11.810293
  edge_length_m: 20.355666
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [10.575625, 6.450544]
  - [30.500374, 10.616777]
  - [24.146063, -8.721679]
- id: robot3
  shape: tri
  centroid: [20.786554, -6.36096]
  rotation_deg: 15.958614
  edge_length_m: 1.051824
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [20.197428, -6.213623]
  - [21.208715, -5.924431]
  - [20.953519, -6.944827]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256, stop: Maximum
    number of iterations has been exceeded., f_search: -1.772627694, refine_status: not run, refine_improved: false,
  f_final: -1.772627694}
