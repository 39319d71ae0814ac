# Procedural suite, easy: a fresh seeded layout every episode.
#
# Chosen (not from the paper): 10 small static obstacles, 2 slow moving
# obstacles, no current, static target. Every layout is checked solvable
# (each AUV can reach the capture points around the static obstacles) before
# the episode starts.
description: "Random layouts, easy: 10 static, 2 slow moving obstacles, no current, static target"
static_obstacles: {count: 10, radius_range: [3.0, 7.0], clearance: 12.0, ensure_reachable: true}
moving_obstacles: {count: 2, motion: linear, speed_range: [1.0, 3.0], radius: 4.0}
current: {kind: none}
target: {position: [150, 150], motion: static}
max_steps: 200
