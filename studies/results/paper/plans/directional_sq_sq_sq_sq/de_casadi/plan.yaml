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
  f: -1.94228307
  alpha: 0.727777288
  beta: 0.030160718
  gamma: 0.272221963
  delta: 0.978668995
  eta: 0.0
  tau: 0.999999251
robots:
- id: robot0
  shape: sq
  centroid: [24.767165, 2.387342]
  rotation_deg: 56.429399
  edge_length_m: 1.014385
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [24.064111, 2.245206]
  - [24.625029, 3.090397]
  - [25.47022, 2.529478]
  - [24.909301, 1.684288]
- id: robot1
  shape: sq
  centroid: [24.407255, 2.710197]
  rotation_deg: 42.029898
  edge_length_m: 1.020939
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [23.686312, 2.747602]
  - [24.444661, 3.431139]
  - [25.128198, 2.672791]
  - [24.369849, 1.989254]
- id: robot2
  shape: sq
  centroid: [18.745252, 4.289507]
  rotation_deg: 88.324465
  edge_length_m: 15.36881
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [10.839445, -3.166925]
  - [11.28882, 12.195314]
  - [26.651059, 11.745939]
  - [26.201684, -3.6163]
- id: robot3
  shape: sq
  centroid: [11.643003, 5.471043]
  rotation_deg: 11.296377
  edge_length_m: 1.019003
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [11.043569, 5.870871]
  - [12.042831, 6.070477]
  - [12.242438, 5.071215]
  - [11.243176, 4.871608]
seed: 0
search: {method: de+casadi, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number
    of iterations has been exceeded., f_search: -0.882528656, refine_status: Maximum_Iterations_Exceeded,
  refine_improved: true, f_final: -1.94228307, refine_points: 1500, refine_maxiter: 60}
