algo: ppo
seed: 0
n_envs: 16
num_threads: 0
torch_threads: 1
total_timesteps: 1200000
env_kwargs:
  w_force: 3.0
  w_saturation: 1.0
  object_size_range_m:
  - 0.0085
  - 0.014
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.99
hyperparams:
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 256
    - 256
    log_std_init: -1.5
eval:
  every_steps: 200000
  episodes: 160
  seed: 100000
checkpoint_every_steps: 400000
