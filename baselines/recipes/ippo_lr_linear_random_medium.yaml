description: "IPPO on random_medium with the learning rate annealed linearly to 0 over 10M samples"
algo: ippo
scenario: random_medium
total_steps: 10000000
seeds: [0, 1, 2]
n_envs: 64
ppo:
  learning_rate: 3.0e-4
  learning_rate_schedule: linear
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
notes: "Written before its runs. ippo_random_medium with one change: the learning rate falls linearly from 3e-4 to 0 over the run (CleanRL's and rl-zoo's PPO default on many tasks). Why: the checkpoint curve of ippo_random_medium is flat from about 6M while its held-out success moves by about 5 points from one checkpoint to the next, the signature of updates that keep moving the policy at a constant step size; annealing should settle the last policy. Budget 10M: the constant-rate curves are flat from 6M, and the annealed rate reaches 0 at the end of the budget."
