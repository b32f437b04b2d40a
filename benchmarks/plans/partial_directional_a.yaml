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
  f: -0.307843361
  alpha: 0.070999179
  beta: 0.322653042
  gamma: 0.363498046
  delta: 0.5
  eta: 0.0
  tau: 0.434497224
robots:
- id: robot0
  shape: tri
  centroid: [23.0, 19.3]
  rotation_deg: 180.0
  edge_length_m: 3.0
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [24.5, 18.433975]
  - [21.5, 18.433975]
  - [23.0, 21.032051]
- id: robot1
  shape: tri
  centroid: [27.0, 16.5]
  rotation_deg: 0.0
  edge_length_m: 3.0
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [25.5, 17.366025]
  - [28.5, 17.366025]
  - [27.0, 14.767949]
- id: robot2
  shape: sq
  centroid: [27.0, 20.0]
  rotation_deg: 0.0
  edge_length_m: 2.5
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [25.75, 21.25]
  - [28.25, 21.25]
  - [28.25, 18.75]
  - [25.75, 18.75]
- id: robot3
  shape: hex
  centroid: [23.2, 16.5]
  rotation_deg: 30.0
  edge_length_m: 1.6
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [21.814359, 17.3]
  - [23.2, 18.1]
  - [24.585641, 17.3]
  - [24.585641, 15.7]
  - [23.2, 14.9]
  - [21.814359, 15.7]
seed: null
search: {method: hand-placed, script: benchmarks/make_partial_plans.py, placement: 'north tower: all four
    robots in the tower; the west wing and the south are uncovered'}
