# pursuit_evasive_fast: pursuit of a moving target (issue 18).
#
# Target: evasive at speed 2.5 per step, half the AUVs' top speed of 5;
# otherwise as pursuit_evasive (flee_radius 60, target.evasion: weighted).
#
# Capture rule (the paper's, unchanged): 4 capture points on a circle of
# radius R = 10 around the target, moving with it; the target is captured at
# the first step at which every point is held at once, each by its assigned
# AUV within D_min = 3. The target never starts captured: every start is far
# from the points (checked at load by the layout check), and the static
# layout is the hand-placed one of paper_no_current_beside, which keeps the
# target and the capture points clear of every obstacle. As it moves, the
# target keeps its centre 15 off every obstacle and wall (target.radius: 15,
# chosen: the capture radius 10 plus room for an AUV on a point), so its capture
# points never end up inside an obstacle or outside the workspace.
#
# Layout: a copy of configs/paper_no_current_beside.yaml (the paper's
# Section VI-A setting as laid out here: 4 AUVs at max speed 5 from the
# corners, 18 static obstacles in groups, 4 moving obstacles, no current,
# 200 steps); only the target section differs.
#
# From the paper: the workspace, the AUVs, the capture geometry and rule, the
# sensors. Chosen here (the paper's target is static): the target's motion
# and speed below; it starts at the paper's (150, 150).
description: "Pursuit on the paper layout: an evasive target at 2.5 per step (half the AUVs' top speed) flees the AUVs within 60"
auv:
  count: 4
  max_speed: 5.0
  turn_radius: 10.0
  start_jitter: 2.0  # chosen: seeds move each start by up to 2 in x and y
  starts: [[10, 10, 0.8224], [290, 290, -2.3192], [290, 10, 2.3932], [10, 290, -0.7484]]
target: {position: [150, 150], motion: evasive, speed: 2.5, flee_radius: 60.0, radius: 15.0, evasion: weighted}
capture: {num_points: 4, radius: 10.0, occupy_distance: 3.0, assignment_cost: similarity}
static_obstacles:
  circles:
    # Chosen so that each AUV's red-node chain has three nodes (Table 3 has
    # three or four) and no obstacle lies within 50 of a start, where a vehicle
    # with turning radius R cannot swerve around it.
    # AUV 1 (bottom-left -> (140, 150)): a group right of its chain
    - [52, 40, 9]
    - [78, 84, 12]
    - [96, 104, 9]
    # AUV 2 (top-right -> (160, 150))
    - [236, 240, 11]
    - [218, 214, 8]
    - [190, 184, 10]
    # AUV 3 (bottom-right -> (150, 140))
    - [248, 52, 9]
    - [238, 64, 12]
    - [205, 92, 7]
    # AUV 4 (top-left -> (150, 160))
    - [52, 250, 9]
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
    # Patrols beside the second leg of AUV 1 (fast, Table 2: v_b ~ 14.1) and
    # of AUV 4 (slow, Table 2: v_b ~ 7.1), 14 to the open side of the leg, so
    # that they come at the AUV inside its sonar cone, as in Table 2. The
    # orbit is off the AUVs' chains (v0.1 had it on AUV 2's); the straight
    # one bounces between the side walls across the chains of AUV 1 and 3.
    - {motion: patrol, position: [14.6, 54.0], end: [60.8, 131.2], speed: 14.14, radius: 5, phase: 0.5}
    - {motion: patrol, position: [79.5, 285.4], end: [139.7, 212.0], speed: 7.07, radius: 5, phase: 0.5}
    - {motion: orbit, position: [150, 272], orbit_radius: 12, speed: 4.0, radius: 5}
    - {motion: linear, position: [150, 100], heading: 0.0, speed: 4.0, radius: 5}
current: {kind: none}
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
max_steps: 200
