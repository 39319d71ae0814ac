description: "IPPO on random_medium after a curriculum phase on random_easy"
algo: ippo
scenario: random_medium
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
curriculum:
  - {scenario: random_easy, steps: 3000000}
  - {scenario: random_medium, steps: 7000000}
eval: {every: 1000000, seeds: 30, seed_start: 5000}
notes: "Settings of ippo_random_medium (found on random_easy). The first 3M samples on random_easy (where IPPO reaches 70-90% by 3M), then 7M on random_medium; 10M in all, the budget at which the medium curves of the other recipes have flattened. Evaluated on random_medium throughout."
