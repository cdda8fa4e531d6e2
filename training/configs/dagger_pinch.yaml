# DAgger: the privileged oracle distilled into a residual student with 5 steps of memory and full
# authority (scale 2: any action is reachable from the scripted one), on `hard`. Every key is
# documented in training/distill.py.
seed: 0
n_envs: 16
num_threads: 1
torch_threads: 1
env_kwargs: {tier: hard, w_force: 3.0, w_saturation: 1.0}
residual: {scale: 2.0, during: all, smoothing: 0.0, history: 5}
normalize: {norm_obs: true, clip_obs: 10.0}
hyperparams:
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: 0.0001
  policy_kwargs: {net_arch: [256, 256], log_std_init: -2.0}
teacher: oracle
dagger: {iterations: 12, steps_per_iteration: 256, beta0: 1.0, beta_decay: 0.6, epochs: 8, batch_size: 1024, learning_rate: 0.001}
eval: {episodes: 160, seed: 300000}
