description: "IPPO on random_medium with the last 4 observations stacked (SB3's VecFrameStack)"
algo: ippo
scenario: random_medium
total_steps: 10000000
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
eval: {every: 1000000, seeds: 30, seed_start: 5000}
notes: "ippo_random_medium with frame_stack 4, nothing else changed. Why: the observation has no obstacle velocities (the sonar gives ranges only), and 23 of the 34 held-out failures of pretrained:ippo_random_medium (seeds 6000-6099) are collisions with moving obstacles; 4 stacked frames let the actor see how each beam's range changes. Budget 10M: the 20M runs of ippo_random_medium flattened from about 5M."
