# The map of the seed paper's experiments, in the toolkit's native map format.
#
# boundary: the outer limit, [x, y] in metres in the map frame (x east, y north,
#   REP 103); either winding is accepted and the ring is closed implicitly.
# obstacles: none in this map.
# geo_origin: where the map frame sits on the Earth (here Bristol, UK), used only
#   to export routes and estimates as GPS coordinates; yaw_deg is the angle of the
#   map x-axis from east, counter-clockwise.
#
# Free area: 901 m^2.  Bounds: x -9 .. 35, y -12 .. 22.
boundary:
  - [-9, -4]
  - [17, -4]
  - [17, -10]
  - [23, -12]
  - [29, -12]
  - [35, -9]
  - [35, 12]
  - [29, 12]
  - [29, 22]
  - [21, 22]
  - [21, 14]
  - [3, 14]
  - [3, 8]
  - [-9, 8]
obstacles: []
geo_origin:
  lat: 51.4545
  lon: -2.5879
  alt: 10.0
  yaw_deg: 0.0
