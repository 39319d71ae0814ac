# Training family around random_medium (chosen): its wandering target, with
# the current, obstacle counts, forms and speeds, starts and top speed drawn
# per episode as in easy_family, over random_medium's harder ranges.
description: "random_medium, randomized per episode: current 0-2.5 any angle, 15-25 static, 2-6 moving of any form up to 6, starts, max_speed 4-6.6"
base: random_medium
family:
  current_kinds: [none, uniform]
  current_magnitude: [0.0, 2.5]
  current_angle: [0.0, 6.283185307179586]
  static_count: [15, 25]
  static_radius_max: [7.0, 11.0]
  moving_count: [2, 6]
  moving_motions: [linear, orbit, patrol, random_walk]
  moving_speed_max: [3.0, 6.0]
  patrol_length_max: [40.0, 140.0]
  start_jitter: [0.0, 15.0]
  perimeter_starts: 0.5
  max_speed: [4.0, 6.6]
