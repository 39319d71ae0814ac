description: "IPPO on random_medium with the collision penalty tripled (rewards.collision 30)"
algo: ippo
scenario: random_medium
set: [rewards.collision=30.0]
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
eval: {every: 1000000, seeds: 30, seed_start: 5000}
notes: "ippo_random_medium's settings and a 10M budget (its 20M runs flattened from about 5M), with one change to the reward: the collision weight goes from 10 to 30 (rewards.collision; success is measured as before, and the evaluation and held-out episodes use the default rewards, which do not change what a policy sees). Why: every held-out failure (34-46 per seed, seeds 6000-6099) of every IPPO, MAPPO and BC seed ends in a lost AUV, none in a timeout; the default penalty equals the success bonus, while progress toward the point pays about 20-40 per AUV and episode. The first reward-weight variant tried; written before its runs."
