# Paper Section VI-A: multi-AUV capture without current.
#
# From the paper: 300 x 300 workspace; 4 AUVs starting near the corners
# (their Table 3 sub-target chains start there); target static at
# (150, 150); 4 capture points on a circle of radius R = 10; a point is
# occupied within D_min = 3; turning radius R = 10; sonar S-angle pi/4;
# dynamic obstacles crossing the paths of AUV 1 (fast, about 14 per step,
# Table 2 rows 18-21) and AUV 4 (slow, about 7 per step, rows 13-16).
# Chosen here (the paper publishes no layout): the obstacle groups below,
# placed so that each AUV's straight line to its capture point is blocked
# and the detours pass near the Table 3 red nodes (AUV 1: (12.7, 35.8),
# (32.7, 55.8), (67.7, 101.8); AUV 2: (277.3, 263.2), (227.3, 203.2),
# (197.3, 163.2); AUV 3: (276.8, 47.3), (226.8, 97.3); AUV 4: (46.8, 277.3),
# (96.8, 227.3)), a few scattered obstacles elsewhere (20 in all), the two
# crossing patrols' tracks, two more moving obstacles, max speed 5, 200 steps.
description: "Paper VI-A: 4 AUVs, 20 static obstacle groups, 4 moving obstacles (7 and 14 per step crossers), no current"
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
current: {kind: none}
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
max_steps: 200
