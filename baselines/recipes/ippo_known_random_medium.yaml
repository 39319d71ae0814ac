description: "IPPO on random_medium with the planners' knowledge in the observation (the static map's 4 nearest circles, the team's sonar sightings) and 2 stacked frames"
algo: ippo
scenario: random_medium
set: [observation.nearest_static=4, observation.team_sightings=true]
total_steps: 10000000
seeds: [0, 1, 2]
n_envs: 64
frame_stack: 2
ppo:
  learning_rate: 3.0e-4
  n_steps: 128
  batch_size: 512
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  net_arch: [64, 64]
  activation: tanh
normalize: {obs: true, reward: true}
eval: {every: 1000000, seeds: 30, seed_start: 5000}
notes: "ippo_random_medium's settings (not searched again) with two changes. (1) The observation gets what bnwn knows and the default observation lacks: the static obstacle map (here its 4 nearest circles, observation.nearest_static) and the moving obstacles any live AUV's sonar sees this step (observation.team_sightings, bnwn's share_sightings). Why: of the 34-43 held-out failures (seeds 6000-6099) of each IPPO, MAPPO and BC seed, 10-17 are static-obstacle collisions, which a policy that knows the map should not have, and 20-30 moving-obstacle ones. (2) frame_stack 2, so each moving obstacle's slot shows its motion (the sonar gives no velocity); ippo_stack4_random_medium showed stacking alone does not move the plateau. Budget 10M: every earlier random_medium recipe flattened by 6-8M."
