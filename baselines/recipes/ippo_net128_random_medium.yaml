description: "IPPO on random_medium with a 128 x 128 actor and critic (the winner of a search on random_medium)"
algo: ippo
scenario: random_medium
total_steps: 20000000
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
  net_arch: [128, 128]
  activation: tanh
normalize: {obs: true, reward: true}
eval: {every: 1000000, seeds: 30, seed_start: 5000}
notes: "Search on random_medium (seed 0, 8M samples, each one change from ippo_random_medium, held-out seeds 6000-6099 with the exported actor): ippo_random_medium itself 58% (its seeds 1 and 2: 60%, 60%; checkpoints at 8M of its 20M runs); gamma 0.995 65%; 10 epochs with batch 2048 61%; net_arch 128 x 128 69% (chosen; about 1.3x the wall-clock per sample). One seed per setting: seed-to-seed spread at 8M is a few points, so the search ranks the settings only roughly; the recipe's three seeds are the test. Budget 20M: checkpoints every 2M are evaluated on the held-out seeds to see where the curve flattens."
