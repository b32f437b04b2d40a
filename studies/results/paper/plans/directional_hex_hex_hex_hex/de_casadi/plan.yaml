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
  f: -1.923263187
  alpha: 0.720040864
  beta: 0.035123405
  gamma: 0.279777856
  delta: 0.954108032
  eta: 0.0
  tau: 0.99981872
robots:
- id: robot0
  shape: hex
  centroid: [5.670569, 8.331217]
  rotation_deg: 59.687448
  edge_length_m: 2.038384
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [3.632214, 8.342337]
  - [4.661021, 10.102043]
  - [6.699375, 10.090924]
  - [7.708923, 8.320098]
  - [6.680116, 6.560391]
  - [4.641762, 6.571511]
- id: robot1
  shape: hex
  centroid: [30.379072, 6.31927]
  rotation_deg: 30.530084
  edge_length_m: 1.003794
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [29.505155, 6.813103]
  - [30.369786, 7.323021]
  - [31.243702, 6.829188]
  - [31.252989, 5.825437]
  - [30.388359, 5.315519]
  - [29.514442, 5.809352]
- id: robot2
  shape: hex
  centroid: [21.767474, 3.281483]
  rotation_deg: 7.23209
  edge_length_m: 8.845203
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [16.415727, 10.323956]
  - [25.190561, 11.437468]
  - [30.542308, 4.394996]
  - [27.119221, -3.760989]
  - [18.344388, -4.874501]
  - [12.992641, 2.167971]
- id: robot3
  shape: hex
  centroid: [24.9521, 19.496278]
  rotation_deg: 34.85832
  edge_length_m: 1.060528
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [23.992046, 19.946852]
  - [24.862281, 20.552996]
  - [25.822335, 20.102422]
  - [25.912153, 19.045704]
  - [25.041918, 18.43956]
  - [24.081864, 18.890134]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number
    of iterations has been exceeded., f_search: -1.347357447, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -1.923263187, refine_points: 1500, refine_maxiter: 60}
