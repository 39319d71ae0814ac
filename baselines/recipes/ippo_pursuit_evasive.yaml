description: "IPPO (one PPO actor and critic shared by all AUVs) on pursuit_evasive: capture a target that flees at 1.5 per step"
algo: ippo
scenario: pursuit_evasive
total_steps: 12000000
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
eval: {every: 500000, seeds: 30, seed_start: 5000}
notes: "Settings copied from ippo_random_easy (searched on random_easy, see that recipe's notes and baselines/recipes/README.md); not searched on this scenario. Budget first 6M (where the random_easy curves had flattened); raised to 12M because at 6M the return was still rising and success had just left 0% (the runs were resumed from their 6M checkpoints)."
