# Procedural patrol suite: short patrols that turn round just before they cross the AUVs' legs.
#
# The crossing suite's obstacles come at an AUV on long patrols (up to 200),
# mostly on their first pass: the straight approach a constant-velocity
# prediction handles. Here each obstacle patrols a short segment and its
# deadly pass starts at a turn-round a few steps before it reaches the leg,
# then it comes back: a periodic band across the leg (issue 32's layouts).
# From the paper: 300 x 300 workspace, 4 AUVs from the corners, R = 10,
# D_min = 3, S-angle pi/4, max speed 5 (= E1).
# Chosen (not from the paper), laid by rule and not tuned to any planner:
# one patrol per AUV, aimed by moving_obstacles.crossing as in the crossing
# suite (it reaches the point P the AUV would reach at top speed along its
# straight leg at a step drawn in 8-25, closing in from a bearing of 0-1.0
# rad off the AUV's heading on a random side: from ahead to just past the
# sonar cone's edge at 0.785), at 5-15 per step, on a segment 40-100 long
# whose turn-round lies 1-4 steps of the obstacle's motion before P (cut at
# the walls). 10 static obstacles kept 10 from the straight legs, a static
# target anywhere in the central half, 200 steps. Every layout is checked
# solvable by a wait schedule: each AUV has a speed, one of 0.5-1.0 (in
# steps of 0.05) times its VVS ground speed along its straight leg, at which
# its run from the first step, then its hold on the capture point, keeps 3
# clear of every obstacle under the env's swept-contact rule (both move on
# straight chords within each step). Slowing, not a start delay: in a current
# a turn-limited AUV cannot hold its start (it drifts 15-37 before it has
# turned into the current).
# Here under the paper's static current (Section VI-B); the aim and the
# check take the current each AUV meets at its start.
description: "Random patrols under the paper's static current (magnitude 2 at 30 deg)"
static_obstacles: {count: 10, radius_range: [4.0, 10.0], clearance: 10.0, ensure_reachable: true}
moving_obstacles:
  count: 4
  motion: patrol
  speed_range: [5.0, 15.0]
  radius: 5.0
  crossing:
    enabled: true
    contact_steps: [8.0, 25.0]
    bearing_range: [0.0, 1.0]
    patrol_length: [40.0, 100.0]
    turn_steps: [1.0, 4.0]
    slow_speeds: [1.0, 0.95, 0.9, 0.85, 0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5]
    check_margin: 3.0
current: {kind: uniform, magnitude: 2.0, angle: 0.5235987755982988}
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
target: {position: null, motion: static}
max_steps: 200
