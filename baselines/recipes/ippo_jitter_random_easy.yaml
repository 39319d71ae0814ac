description: "ippo_random_easy trained with every start moved by up to 15 in x and y (auv.start_jitter=15), for robustness to where the AUVs start (issue 33)"
algo: ippo
scenario: random_easy
set: [auv.start_jitter=15]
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
notes: "ippo_random_easy's settings unchanged (chosen on random_easy, not searched here); only the starts are jittered in training. Evaluated on random_easy as it is (no jitter) and under auv.start_jitter=10, which lies inside its training range. Written before its runs."
