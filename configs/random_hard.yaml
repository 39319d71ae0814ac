# Procedural suite, hard: a fresh seeded layout every episode.
#
# Chosen (not from the paper): 35 static obstacles, 6 moving obstacles as
# fast as the paper's fast one (up to 14 per step), Lamb-Oseen vortices on a
# uniform background current, and an evasive target that flees the AUVs.
# Every layout is checked solvable.
description: "Random layouts, hard: 35 static, 6 fast moving obstacles, vortex current, evasive target"
static_obstacles: {count: 35, radius_range: [4.0, 12.0], clearance: 8.0, ensure_reachable: true}
moving_obstacles:
  count: 6
  motion: [linear, linear, orbit, patrol, patrol, random_walk]
  speed_range: [4.0, 14.0]
  radius: 5.0
current: {kind: vortex, magnitude: 0.5, angle: 0.0, num_vortices: 3, circulation_range: [200.0, 400.0], core_radius: 20.0}
target: {position: null, motion: evasive, speed: 1.5, flee_radius: 50.0}
max_steps: 300
