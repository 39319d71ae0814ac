# The paper's default multi-AUV setting (Section VI), as the env's defaults.
#
# From the paper: 300 x 300 workspace; 4 AUVs; 4 capture points evenly spaced
# on a circle of radius R = 10 around a static target at (150, 150); a point
# is occupied within D_min = 3; turning radius R = 10; sonar S-angle pi/4;
# the static current of Section VI-B (magnitude 2 at 30 degrees).
# Chosen here (the paper gives no values): AUV starts near the corners (the
# chains of Table 3), max speed 5 per step, 20 static obstacles and 4 moving
# obstacles drawn from the episode seed, sonar range 60 with 9 beams,
# 200-step episodes and the reward weights.
description: "Paper default: 4 AUVs, 20 static + 4 moving obstacles, uniform current 2 at 30 deg"
workspace: {width: 300.0, height: 300.0}
auv:
  count: 4
  max_speed: 5.0
  turn_radius: 10.0
target: {position: [150.0, 150.0], motion: static}
capture: {num_points: 4, radius: 10.0, occupy_distance: 3.0, assignment_cost: euclidean}
static_obstacles: {count: 20, radius_range: [4.0, 10.0], clearance: 8.0}
moving_obstacles: {count: 4, motion: linear, speed_range: [3.0, 8.0], radius: 5.0}
current: {kind: uniform, magnitude: 2.0, angle: 0.5235987755982988}
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
max_steps: 200
