algo: ppo
seed: 2
n_envs: 16
num_threads: 1
torch_threads: 1
total_timesteps: 1000000
env_kwargs:
  tier: hard
  w_force: 3.0
  w_saturation: 1.0
residual:
  scale: 0.5
  during: hold
  smoothing: 0.8
  deploy_smoothing: 0.97
normalize:
  norm_obs: true
  norm_reward: true
  clip_obs: 10.0
  gamma: 0.99
hyperparams:
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: 0.0001
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch:
    - 256
    - 256
    log_std_init: -2.0
eval:
  every_steps: 100000
  episodes: 160
  seed: 100000
checkpoint_every_steps: 200000
policy: asymmetric
