# Example warehouse as a ROS map_server map (image written by make_warehouse.py).
#
# A free interior of exactly 30 m x 20 m (map x 0..30, y 0..20) inside a 2-pixel
# occupied wall, an unknown grey margin outside the wall, six 8 m x 1 m shelves in
# two rows (y 5..6 and 14..15; x 2..10, 11..19, 20..28) and a small unknown grey
# disc (radius 0.5 m, 316 pixels = 0.79 m^2) near the top-left corner at (1, 19).
# Free area: 600 - 48 - 0.79 = 551.21 m^2.
#
# Pixel values are map_saver's: free 254, occupied 0, unknown 205.  free_thresh is
# the ROS 1 map_saver value 0.196: with Nav2's default 0.25 the unknown grey 205
# (occupancy 1 - 205/255 = 0.196) would count as free.
image: warehouse.pgm
mode: trinary
resolution: 0.05
origin: [-2.0, -1.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
