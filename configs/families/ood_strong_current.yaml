# Out-of-distribution test set (chosen): random_medium under a uniform
# current of 3-4 in any direction, past both training families' 2.5.
description: "out of distribution: random_medium under a uniform current of 3-4 in any direction"
base: random_medium
family:
  current_kinds: [uniform]
  current_magnitude: [3.0, 4.0]
  current_angle: [0.0, 6.283185307179586]
