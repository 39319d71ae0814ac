description: "IPPO on the randomized families easy_family and medium_family (a member drawn per world per episode)"
algo: ippo
scenario: random_easy
family: "easy_family,medium_family"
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
normalize: {obs: true, reward: true, obs_var_floor: 0.001}
eval: {every: 1000000, seeds: 100, seed_start: 5000}
notes: "ippo_random_easy's settings (not tuned for the families), 10M samples: the families step about twice as slowly as one scenario. Evaluation seed s plays the member of seed s of family s % 2 (episode_config); seeds 5000-5099 are disjoint from every test seed of the protocol. Written before its runs."
