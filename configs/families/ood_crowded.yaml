# Out-of-distribution test set (chosen): random_medium with more static
# obstacles (28-34) and more, faster moving ones (7-8 at up to 7-8) than
# either training family draws.
description: "out of distribution: random_medium with 28-34 static and 7-8 moving obstacles at up to 7-8"
base: random_medium
family:
  static_count: [28, 34]
  moving_count: [7, 8]
  moving_motions: [linear, orbit, patrol, random_walk]
  moving_speed_max: [7.0, 8.0]
