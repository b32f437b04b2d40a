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
  f: -2.004348269
  alpha: 0.828225608
  beta: 0.050163658
  gamma: 0.162440607
  delta: 0.942480418
  eta: 0.0
  tau: 0.990666215
robots:
- id: robot0
  shape: tri
  centroid: [14.670057, 3.657607]
  rotation_deg: 5.055243
  edge_length_m: 1.190269
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [14.04696, 3.947431]
  - [15.2326, 4.052313]
  - [14.73061, 2.973078]
- id: robot1
  shape: tri
  centroid: [-0.036951, 1.305839]
  rotation_deg: 50.624718
  edge_length_m: 6.629573
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-3.619218, -0.042411]
  - [0.586564, 5.082298]
  - [2.921801, -1.12237]
- id: robot2
  shape: sq
  centroid: [22.372671, 3.526496]
  rotation_deg: 31.562872
  edge_length_m: 13.816661
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [12.870261, 5.796798]
  - [24.642972, 13.028906]
  - [31.875081, 1.256195]
  - [20.102369, -5.975914]
- id: robot3
  shape: hex
  centroid: [12.328289, 7.096111]
  rotation_deg: 3.073788
  edge_length_m: 1.061481
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [11.749019, 7.985598]
  - [12.808973, 8.042517]
  - [13.388243, 7.153029]
  - [12.907559, 6.206623]
  - [11.847605, 6.149704]
  - [11.268335, 7.039192]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256,
  stop: Maximum number of iterations has been exceeded., f_search: -1.808273486, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -2.004348269, refine_points: 1500, refine_maxiter: 60}
