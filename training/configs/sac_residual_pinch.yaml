# Residual SAC on the `hard` tier: the residual, task weights and evaluation of
# ppo_residual_pinch.yaml as it was before its ensemble (scale 0.2, one seed, deployed behind
# β = 0.95) with SAC's hyperparameters of sac_pinch.yaml. Every key is documented in
# training/train.py.
algo: sac
seed: 0
n_envs: 8
num_threads: 0
torch_threads: 1
total_timesteps: 300000
env_kwargs: {tier: hard, w_force: 3.0, w_saturation: 1.0}
residual: {scale: 0.2, during: hold, smoothing: 0.8}
normalize: {norm_obs: true, norm_reward: false, clip_obs: 10.0, gamma: 0.99}
hyperparams:
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 1
  gamma: 0.99
  tau: 0.005
  policy_kwargs: {net_arch: [256, 256]}
eval: {every_steps: 50000, episodes: 160, seed: 100000}
checkpoint_every_steps: 100000
