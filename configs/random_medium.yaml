# Procedural suite, medium: a fresh seeded layout every episode.
#
# Chosen (not from the paper): 20 static obstacles, 4 moving obstacles of
# mixed motion forms up to the AUVs' speed, the paper's static current
# (magnitude 2 at 30 degrees), a slowly wandering target drawn in the central
# half of the workspace. Every layout is checked solvable.
description: "Random layouts, medium: 20 static, 4 mixed moving obstacles, uniform current 2, wandering target"
static_obstacles: {count: 20, radius_range: [4.0, 10.0], clearance: 10.0, ensure_reachable: true}
moving_obstacles:
  count: 4
  motion: [linear, orbit, patrol, random_walk]
  speed_range: [2.0, 5.0]
  radius: 5.0
current: {kind: uniform, magnitude: 2.0, angle: 0.5235987755982988}
target: {position: null, motion: random_walk, speed: 0.5, turn_std: 0.3}
max_steps: 250
