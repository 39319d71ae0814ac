# Training family around random_easy (chosen, not from the paper): every
# episode draws its current (none, or uniform up to 2.5 in any direction),
# the number and size of the static obstacles, the number, motion forms and
# speed of the moving ones, the start jitter, corner or border starts and the
# AUVs' top speed. Every layout is checked solvable at reset, as in random_easy.
description: "random_easy, randomized per episode: current 0-2.5 any angle, 5-15 static, 1-4 moving of any form, starts, max_speed 4-6"
base: random_easy
family:
  current_kinds: [none, uniform]
  current_magnitude: [0.0, 2.5]
  current_angle: [0.0, 6.283185307179586]
  static_count: [5, 15]
  static_radius_max: [5.0, 8.0]
  moving_count: [1, 4]
  moving_motions: [linear, orbit, patrol, random_walk]
  moving_speed_max: [1.5, 4.0]
  patrol_length_max: [40.0, 120.0]
  start_jitter: [0.0, 15.0]
  perimeter_starts: 0.5
  max_speed: [4.0, 6.0]
