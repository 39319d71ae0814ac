description: "IPPO on random_easy with the last 4 observations stacked (SB3's VecFrameStack)"
algo: ippo
scenario: random_easy
total_steps: 5000000
seeds: [0, 1, 2]
n_envs: 64
frame_stack: 4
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
notes: "ippo_random_easy with frame_stack 4, nothing else changed. Why: 5 of the 7 held-out failures of pretrained:ippo_random_easy (seeds 6000-6099) are collisions with moving obstacles, and the observation has no obstacle velocities (the sonar gives ranges only). Budget 5M: the 6M runs of ippo_random_easy flattened by 4-5M."
