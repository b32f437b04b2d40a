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
  f: -1.808273486
  alpha: 0.634186326
  beta: 0.029933069
  gamma: 0.364024683
  delta: 0.823236877
  eta: 0.0
  tau: 0.998211009
robots:
- id: robot0
  shape: tri
  centroid: [16.081886, 3.916724]
  rotation_deg: 2.185129
  edge_length_m: 1.127944
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [15.505909, 4.220593]
  - [16.633032, 4.2636]
  - [16.106715, 3.265979]
- id: robot1
  shape: tri
  centroid: [-2.554366, -1.176149]
  rotation_deg: 115.116764
  edge_length_m: 3.417629
  antenna_offsets_deg: [30.0, -30.0]
  waypoints:
  - [-2.722333, -3.142156]
  - [-4.172995, -0.047682]
  - [-0.767771, -0.338609]
- id: robot2
  shape: sq
  centroid: [26.748853, 1.567699]
  rotation_deg: 32.656018
  edge_length_m: 11.038765
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [19.123719, 3.236379]
  - [28.417534, 9.192833]
  - [34.373987, -0.100982]
  - [25.080172, -6.057436]
- id: robot3
  shape: hex
  centroid: [10.853574, 5.754076]
  rotation_deg: 13.351255
  edge_length_m: 1.362301
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [9.918397, 6.744685]
  - [11.243878, 7.059267]
  - [12.179055, 6.068658]
  - [11.788751, 4.763467]
  - [10.46327, 4.448884]
  - [9.528093, 5.439493]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256, stop: Maximum
    number of iterations has been exceeded., f_search: -1.808273486, refine_status: not run, refine_improved: false,
  f_final: -1.808273486}
