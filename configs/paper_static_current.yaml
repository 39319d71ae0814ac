# Paper Section VI-B: the paper_no_current layout under a static current.
#
# From the paper: a uniform current of magnitude 2 at 30 degrees from the x axis
# (counter-clockwise positive), measured by each AUV at its own position.
# Layout, starts and moving obstacles: as in paper_no_current (see its header
# for what is taken from the paper and what is chosen).
description: "Paper VI-B: paper_no_current layout under a uniform current, magnitude 2 at 30 deg"
auv:
  count: 4
  max_speed: 5.0
  turn_radius: 10.0
  start_jitter: 2.0  # chosen: seeds move each start by up to 2 in x and y
  starts: [[10, 10, 0.8224], [290, 290, -2.3192], [290, 10, 2.3932], [10, 290, -0.7484]]
target: {position: [150, 150], motion: static}
capture: {num_points: 4, radius: 10.0, occupy_distance: 3.0, assignment_cost: similarity}
static_obstacles:
  circles:
    # AUV 1 (bottom-left -> (140, 150)): groups right of its red nodes
    - [32, 26, 9]
    - [44, 40, 8]
    - [78, 84, 12]
    - [96, 104, 9]
    # AUV 2 (top-right -> (160, 150))
    - [270, 278, 8]
    - [236, 240, 11]
    - [218, 214, 8]
    - [190, 184, 10]
    # AUV 3 (bottom-right -> (150, 140))
    - [266, 28, 9]
    - [238, 64, 12]
    - [205, 92, 7]
    # AUV 4 (top-left -> (150, 160))
    - [36, 262, 9]
    - [70, 232, 8]
    - [104, 194, 10]
    # elsewhere
    - [150, 60, 10]
    - [60, 150, 12]
    - [245, 150, 10]
    - [150, 245, 9]
    - [200, 30, 7]
    - [30, 205, 7]
moving_obstacles:
  obstacles:
    # crosses AUV 1's path near its third red node, fast (Table 2: v_b ~ 14.1)
    - {motion: patrol, position: [30, 150], end: [150, 30], speed: 14.14, radius: 5, phase: 0.1}
    # crosses AUV 4's path near its second red node, slow (Table 2: v_b ~ 7.1)
    - {motion: patrol, position: [60, 190], end: [140, 280], speed: 7.07, radius: 5, phase: 0.0}
    - {motion: orbit, position: [120, 265], orbit_radius: 15, speed: 4.0, radius: 5}
    - {motion: linear, position: [150, 120], heading: 0.0, speed: 4.0, radius: 5}
current: {kind: uniform, magnitude: 2.0, angle: 0.5235987755982988}
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
max_steps: 200
