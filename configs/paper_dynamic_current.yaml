# Paper Section VI-C: the paper_no_current layout under a time-varying current.
#
# From the paper: amplitude and angle change piecewise linearly, and the current
# is updated once per 3 waypoint updates (update_interval: 3).
# Chosen here: the breakpoints. The paper shows its series only in Fig. 15a and
# ties the breakpoints to sub-target arrivals; these times and values are ours,
# in the same range as the static case (magnitude up to 2.5).
# Layout, starts and moving obstacles: as in paper_no_current (see its header
# for what is taken from the paper and what is chosen), except that the two
# crossers are timed for this current (docs/lay_paper_crossings.py).
description: "Paper VI-C: paper_no_current layout, piecewise-linear current updated every 3 steps"
auv:
  count: 4
  # Table 2: at constant tau, lambda_hw falls by 0.5 per iteration, i.e. the AUV
  # advances tau per iteration, 6.41 for AUV 4; E1 + psi1 v_e = 6.6 is the largest
  # axial step a slow obstacle asks for. The AUV cruises at E1 = 5.
  max_speed: 6.6
  turn_radius: 10.0
  start_jitter: 2.0  # chosen: seeds move each start by up to 2 in x and y
  # Off the corner diagonals by 6 so that Table 3's assignment (AUV 1 -> (140, 150), ...) holds
  # whatever the jitter (on the diagonal the two nearest capture points tie).
  starts: [[10, 16, 1.0623], [284, 290, -1.9668], [284, 10, 2.7484], [16, 290, -0.3548]]  # facing the first leg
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
    # Table 2's two crossers, laid out by rule (docs/lay_paper_crossings.py prints
    # these entries): each crosses its AUV's red-node path, flown at E1 = 5 per
    # iteration through the water (with VVS in this scenario's current) from
    # the nominal start, at the contact iteration (the last of
    # Table 2's rows: 21 for AUV 1, 16 for AUV 4), at 135 degrees to the
    # AUV's direction of approach, from ahead (inside the sonar cone while it closes in) and
    # from the side away from the AUV's obstacle group, patrolling up to 100
    # either side of the contact point.
    # AUV 1: contact at iteration 21 at (84.3, 126.2), seen at bearing 28 deg off its heading
    - {motion: patrol, position: [76.23, 225.85], end: [92.28, 26.49], speed: 14.14, radius: 5, phase: 0.9849, clockwise: true}
    # AUV 4: contact at iteration 16 at (88.2, 252.6), seen at bearing -5 deg off its heading
    - {motion: patrol, position: [104.14, 153.87], end: [81.36, 295.00], speed: 7.07, radius: 5, phase: 0.0919, clockwise: true}
    # Two more, kept from the earlier layout (chosen): an orbit off the AUVs'
    # chains and a straight one bouncing between the side walls across the
    # chains of AUV 1 and AUV 3.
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
