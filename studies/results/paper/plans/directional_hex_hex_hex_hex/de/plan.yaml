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
  f: -1.347357447
  alpha: 0.509401149
  beta: 0.141438898
  gamma: 0.338182138
  delta: 0.52724764
  eta: 0.0
  tau: 0.847583287
robots:
- id: robot0
  shape: hex
  centroid: [28.353367, 2.28451]
  rotation_deg: 9.833296
  edge_length_m: 2.726864
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [26.606658, 4.3785]
  - [29.293461, 4.844199]
  - [31.04017, 2.75021]
  - [30.100076, 0.190521]
  - [27.413273, -0.275179]
  - [25.666564, 1.818811]
- id: robot1
  shape: hex
  centroid: [33.055401, 6.730138]
  rotation_deg: 47.230769
  edge_length_m: 1.164947
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [31.919266, 6.987621]
  - [32.71032, 7.842802]
  - [33.846455, 7.58532]
  - [34.191537, 6.472656]
  - [33.400483, 5.617475]
  - [32.264347, 5.874957]
- id: robot2
  shape: hex
  centroid: [24.827862, -3.587663]
  rotation_deg: 38.419275
  edge_length_m: 7.414869
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [17.932773, -0.860387]
  - [23.742208, 3.747297]
  - [30.637296, 1.020021]
  - [31.72295, -6.314938]
  - [25.913516, -10.922622]
  - [19.018428, -8.195346]
- id: robot3
  shape: hex
  centroid: [26.782641, 18.953239]
  rotation_deg: 45.049517
  edge_length_m: 1.347797
  antenna_offsets_deg: [60.0, -60.0]
  waypoints:
  - [25.480468, 19.300949]
  - [26.432681, 20.254809]
  - [27.734854, 19.907098]
  - [28.084814, 18.605528]
  - [27.132602, 17.651669]
  - [25.830429, 17.999379]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, generations: 3, candidates: 256, stop: Maximum number of
    iterations has been exceeded., f_search: -1.347357447, refine_status: not run, refine_improved: false,
  f_final: -1.347357447}
