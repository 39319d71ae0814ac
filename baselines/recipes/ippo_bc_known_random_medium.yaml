description: "IPPO on random_medium with the planners' knowledge in the observation, started from a behaviour clone of bnwn (300 expert episodes), then PPO"
algo: ippo
scenario: random_medium
set: [observation.nearest_static=4, observation.team_sightings=true]
total_steps: 10000000
seeds: [0, 1, 2]
n_envs: 64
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
demos: {policy: bnwn, episodes: 300, seed: 200000, epochs: 30, successful_only: false}
notes: "ippo_bc_random_medium (the same settings, budget, expert and demonstration seeds) with the observation options of ippo_known_random_medium: the 4 nearest circles of the static map and the team's sonar sightings, which bnwn acts on. One frame (demonstrations record single observations). Why: ippo_known_random_medium learned more slowly per sample than IPPO with the default observation (3-17% against 53% at 4M); the clone starts PPO from the expert's behaviour, and with the map in its input it can fit more of what bnwn does. Written before its runs."
