# paper_dynamic_current_beside: the layout paper_dynamic_current had before issue 13, kept for comparison.
# Its patrols at 14.14 and 7.07 per step run beside the legs of AUV 1 and
# AUV 4 instead of crossing them, so DJ rarely fires for those AUVs; the
# re-laid paper_dynamic_current has real crossings (Table 2's situation).
#
# Paper Section VI-C: the paper_no_current_beside layout under a time-varying current.
#
# From the paper: amplitude and angle change piecewise linearly, and the current
# is updated once per 3 waypoint updates (update_interval: 3).
# Chosen here: the breakpoints. The paper shows its series only in Fig. 15a and
# ties the breakpoints to sub-target arrivals; these times and values are ours,
# in the same range as the static case (magnitude up to 2.5).
# Layout, starts and moving obstacles: as in paper_no_current_beside (see its header
# for what is taken from the paper and what is chosen).
description: "Pre-issue-13 layout (patrols beside the legs) of paper VI-C: paper_no_current_beside layout, piecewise-linear current updated every 3 steps"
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
current:
  kind: piecewise
  times: [0, 15, 30, 45, 60, 90]
  magnitudes: [1.0, 2.0, 1.5, 2.5, 1.8, 2.2]
  angles: [0.5, 1.0, 0.3, -0.4, 0.6, 0.9]
  update_interval: 3
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
max_steps: 200
