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
  f: -1.806709177
  alpha: 0.698017962
  beta: 0.11367584
  gamma: 0.298747977
  delta: 0.902404465
  eta: 0.0
  tau: 0.996765939
robots:
- id: robot0
  shape: sq
  centroid: [-3.349544, 6.706539]
  rotation_deg: 39.27356
  edge_length_m: 1.070146
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [-4.102475, 6.782043]
  - [-3.27404, 7.459471]
  - [-2.596612, 6.631036]
  - [-3.425047, 5.953608]
- id: robot1
  shape: sq
  centroid: [22.38518, -6.885787]
  rotation_deg: 80.551209
  edge_length_m: 6.09329
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [18.879714, -9.390942]
  - [19.880025, -3.380322]
  - [25.890645, -4.380633]
  - [24.890334, -10.391253]
- id: robot2
  shape: sq
  centroid: [20.377555, -0.142923]
  rotation_deg: 7.201247
  edge_length_m: 1.315712
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [19.642423, 0.427278]
  - [20.947756, 0.592209]
  - [21.112687, -0.713124]
  - [19.807353, -0.878055]
- id: robot3
  shape: sq
  centroid: [11.280774, 5.700706]
  rotation_deg: 55.102566
  edge_length_m: 8.257094
  antenna_offsets_deg: [45.0, -45.0]
  waypoints:
  - [5.532654, 4.676544]
  - [10.256612, 11.448827]
  - [17.028895, 6.724868]
  - [12.304936, -0.047414]
seed: 0
search: {method: de, popsize: 64, maxiter: 3, init: feasible, generations: 3, candidates: 256, stop: Maximum
    number of iterations has been exceeded., f_search: -1.806709177, refine_status: not run, refine_improved: false,
  f_final: -1.806709177}
