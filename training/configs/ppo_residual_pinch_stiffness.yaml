# The shipped residual config (ppo_residual_pinch.yaml) on the variable-impedance action: the env's
# seventh action component sets the Cartesian stiffness kcp of eq. (27), log-uniformly over
# 150–3000 N/m; the scripted base holds the paper's 1333 N/m, the residual corrects x_d and f_d by
# at most 0.5 of each normalised component and kcp by up to 2 (the whole range), with an
# exploration of its own on kcp (log_std −1 against −2: with the x_d and f_d σ it kept kcp within
# ±3 % of its base); 7 of the 16 training envs run clean tiers, 3 `shapes`, 2 `force_tracking` and
# 2 `model_error` (trained on `hard` alone it lost them; with `shapes` alone it was level with the
# scripted grasp on the other two). Members chosen on validation seeds 300000… (not
# the shipped policy's 100000…). Every variant measured: training/policies/ppo_residual_pinch/README.md
# ("A variable-impedance action").
algo: ppo
ensemble_seeds: [0, 1, 2]
n_envs: 16
num_threads: 1
torch_threads: 1
total_timesteps: 1000000
env_kwargs: {tier: hard, w_force: 3.0, w_saturation: 1.0, stiffness_range_n_per_m: [150.0, 3000.0]}
residual: {scale: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 2.0], during: hold, smoothing: 0.8, deploy_smoothing: 0.97}
policy: asymmetric
mix: {shapes: 3, force_tracking: 2, model_error: 2}
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
hyperparams:
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: 0.0001
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [256, 256], log_std_init: [-2.0, -2.0, -2.0, -2.0, -2.0, -2.0, -1.0]}
eval: {every_steps: 100000, episodes: 160, seed: 300000}
checkpoint_every_steps: 200000
