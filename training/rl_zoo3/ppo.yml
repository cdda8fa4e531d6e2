# rl-baselines3-zoo hyperparameters of Pinch-v1, the same as training/configs/ppo_pinch.yaml:
#   python -m rl_zoo3.train --algo ppo --env tendon_env/Pinch-v1 --gym-packages tendon_env \
#       --conf-file training/rl_zoo3/ppo.yml --env-kwargs w_force:3.0 w_saturation:1.0
# (rl-zoo3 takes env keyword arguments on the command line only.) Without --conf-file the zoo
# falls back to its "default" PPO hyperparameters, which also run.
tendon_env/Pinch-v1:
  n_envs: 16
  n_timesteps: !!float 3.2e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0, 'gamma': 0.99}"
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: !!float 3e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-1.5)"
