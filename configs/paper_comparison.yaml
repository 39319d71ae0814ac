# Paper Section VI-D (Table 4, Fig. 16-18): one AUV among static obstacles.
#
# From the paper: a single AUV from a workspace corner to a capture point of
# the target at (150, 150); static obstacles only; no current. Table 4: path
# length 207.51 (BNWN) / 232.05 (improved APF) / 299.20 (A*), turns 3 / 14 /
# 19. The straight line from the corner (0, 0) to (140, 150) is 205.18 long,
# which fixes the start and the capture point. Three turns are four legs,
# which matches Table 3's chain for AUV 1: (12.69, 35.82) -> (32.69, 55.82)
# -> (67.69, 101.82) -> (140, 150).
# Chosen here: the start (1, 1) (the AUV must start inside the workspace;
# straight line 203.8), one capture point at (140, 150) (angle_offset pi), and
# 200 steps. The paper gives no obstacle positions, so they were found by a
# search whose only target was the red-node chain: three circles, two of them
# across the straight line, for which BNWN's chain (eq. 1-6, zeta_high 1.5)
# from the start is Table 3's AUV-1 chain to within 1.1 units at every node.
# No policy's path length entered the search. (Earlier versions of this file held the
# AUV-1 obstacle group of paper_no_current, whose chain was 216 long against
# the paper's 211.)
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
    - [34.8, 21.4, 11.2]  # across the line near the start: the first red node goes round it
    - [13.5, 72.7, 13.3]  # bounds the detour on the left
    - [85.3, 81.7, 14.0]  # across the line half way: the third red node goes round it
moving_obstacles: {count: 0}
current: {kind: none}
max_steps: 200
