description: "IPPO (one PPO actor and critic shared by all AUVs) on paper_static_current"
algo: ippo
scenario: paper_static_current
total_steps: 8000000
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
  ent_coef: 0.0
  net_arch: [64, 64]
  activation: tanh
normalize: {obs: false, reward: false}
eval: {every: 500000, seeds: 30, seed_start: 5000}
notes: "search in progress"
