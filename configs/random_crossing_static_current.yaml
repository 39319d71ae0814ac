# Procedural crossing suite under the paper's static current (Section VI-B).
#
# The paper's hard case (Section VI-A, Table 2) as a suite: an obstacle
# crosses an AUV's path just when the AUV gets there, at speeds from slower
# than the AUV to twice the paper's v_e (Table 2's obstacles move at about 7
# and 14 per step), closing in from ahead or from the sides of the sonar cone.
# From the paper: 300 x 300 workspace, 4 AUVs from the corners, R = 10,
# D_min = 3, S-angle pi/4, max speed 5 (= E1).
# Chosen (not from the paper): one patrol per AUV, aimed by
# moving_obstacles.crossing (contact at steps 8-25 at the point the AUV would
# reach at top speed along its straight leg, bearing 0-0.6 rad off the heading (0.6: the paper's fast crosser comes in at 34 deg; the cone's edge at 0.785 leaves room for heading wobble),
# speed 3-15), 10 static obstacles kept 10 from the straight legs, a static
# target anywhere in the central half, no current, 200 steps. Every layout
# is checked solvable: an AUV that stops 3 steps before each contact and
# resumes 3 steps after it keeps 3 clear of every obstacle (check_margin 3:
# room for a real AUV's lag behind that ideal schedule). The same suite under the paper's
# currents: random_crossing_static_current, random_crossing_dynamic_current.
description: "Random crossings under the paper's static current (magnitude 2 at 30 deg)"
static_obstacles: {count: 10, radius_range: [4.0, 10.0], clearance: 10.0, ensure_reachable: true}
moving_obstacles:
  count: 4
  motion: patrol
  speed_range: [3.0, 15.0]
  radius: 5.0
  crossing: {enabled: true, contact_steps: [8.0, 25.0], bearing_range: [0.0, 0.6], half_length: 100.0, wait_lead: 3, check_margin: 3.0}
current: {kind: uniform, magnitude: 2.0, angle: 0.5235987755982988}
sensors: {sonar_range: 60.0, half_angle: 0.7853981633974483, num_beams: 9}
target: {position: null, motion: static}
max_steps: 200
