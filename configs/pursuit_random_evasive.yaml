# pursuit_random_evasive: pursuit of an evasive target on the easy random suite (issue 18).
#
# Target: evasive at speed 1.5 per step (0.3 of the AUVs' top speed of 5),
# starting at (150, 150); it stays put until a live AUV comes within
# flee_radius = 60, then flees the inverse-square-weighted sum of the AUVs
# within that radius, pushed back from the walls (target.evasion: weighted).
#
# Capture rule (the paper's): 4 capture points on a circle of radius 10
# around the target, moving with it; captured at the first step at which
# every point is held at once, each by its assigned AUV within 3. The target
# never starts captured (the default corner starts are far from the points)
# or unreachable: the generated obstacles keep clear of the target and its
# points and every layout is checked solvable before the episode starts; as
# it moves, the target keeps its centre 15 off every obstacle and wall (target.radius:
# 15, chosen: the capture radius 10 plus room for an AUV on a point), so its
# capture points never end up inside an obstacle or outside the workspace.
#
# Based on configs/random_easy.yaml (chosen, not from the paper: 10 small
# static obstacles drawn per seed, 2 slow moving obstacles, no current,
# 200 steps); only the target section differs. The target's motion is ours:
# the paper's target is static.
description: "Random layouts, easy, with an evasive target at 1.5 per step (flees the AUVs within 60)"
static_obstacles: {count: 10, radius_range: [3.0, 7.0], clearance: 12.0, ensure_reachable: true}
moving_obstacles: {count: 2, motion: linear, speed_range: [1.0, 3.0], radius: 4.0}
current: {kind: none}
target: {position: [150, 150], motion: evasive, speed: 1.5, flee_radius: 60.0, radius: 15.0, evasion: weighted}
max_steps: 200
