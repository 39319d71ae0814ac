description: "IPPO (one PPO actor and critic shared by all AUVs) on random_easy"
algo: ippo
scenario: random_easy
total_steps: 6000000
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
eval: {every: 1000000, seeds: 100, seed_start: 5000}
notes: "Search (random_easy, seed 0, 3M samples, 64 worlds, eval on seeds 5000-5029; success at 1/2/3M): A defaults (lr 3e-4, n_steps 128, batch 512, 5 epochs, ent 0, 64x64) 27/67/70%; B ent_coef 0.01 7/50/80%; C lr 1e-3 33/47/77% (noisy); D net 128x128 0/73/67% and 2x slower per sample; E ent_coef 0.01 + VecNormalize obs and reward 0/63/90% (chosen); F ent_coef 0.01, 10 epochs, batch 2048 17% at 1M (20% less wall-clock per sample than E; stopped at 1M for time). Runs: baselines/recipes/README.md."
