# Paper Section VI-D (Table 4, Fig. 16-18): one AUV among static obstacles.
#
# From the paper: a single AUV from a workspace corner to a capture point of
# the target at (150, 150); static obstacles only; no current. Table 4: path
# length 207.51 (BNWN) / 232.05 (improved APF) / 299.20 (A*), turns 3 / 14 /
# 19. The straight line from the corner (0, 0) to (140, 150) is 205.18 long,
# which fixes the start and the capture point.
# Chosen here: the start (1, 1) (the AUV must start inside the workspace;
# straight line 203.8), one capture point at (140, 150) (angle_offset pi), the
# AUV 1 obstacle groups of paper_no_current, and 200 steps.
description: "Paper VI-D / Table 4: one AUV from the corner to (140, 150) among static obstacles"
auv:
  count: 1
  max_speed: 5.0
  turn_radius: 10.0
  start_jitter: 2.0  # chosen: seeds move each start by up to 2 in x and y
  starts: [[1, 1, 0.8201]]
target: {position: [150, 150], motion: static}
capture: {num_points: 1, radius: 10.0, angle_offset: 3.141592653589793, occupy_distance: 3.0}
static_obstacles:
  circles:
    - [32, 26, 9]
    - [44, 40, 8]
    - [78, 84, 12]
    - [96, 104, 9]
    - [60, 150, 12]
    - [150, 60, 10]
moving_obstacles: {count: 0}
current: {kind: none}
max_steps: 200
