description: "IPPO on random_medium, started from a behaviour clone of bnwn (300 expert episodes), then PPO"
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
eval: {every: 1000000, seeds: 30, seed_start: 5000}
demos: {policy: bnwn, episodes: 300, seed: 200000, epochs: 30, successful_only: false}
notes: "The settings of ippo_random_medium (found on random_easy, not searched here) and a 10M budget, with the actor and critic first fitted to 300 bnwn episodes on seeds 200000-200299 (apart from the evaluation seeds 5000-5029 and the held-out 6000-6099); the demonstrations are normalized with the same VecNormalize statistics that PPO then uses. Not tuned: written before its runs."
