# A smoke-test configuration of training/distill.py (tests use it): the oracle distilled into a
# residual student with memory, two short iterations.
seed: 0
n_envs: 2
num_threads: 1
torch_threads: 1
env_kwargs: {tier: hard}
residual: {scale: 2.0, during: all, smoothing: 0.0, history: 3}
normalize: {norm_obs: true, clip_obs: 10.0}
hyperparams: {n_steps: 16, batch_size: 16, policy_kwargs: {net_arch: [32, 32], log_std_init: -2.0}}
teacher: oracle
dagger: {iterations: 2, steps_per_iteration: 16, beta0: 1.0, beta_decay: 0.5, epochs: 2, batch_size: 16, learning_rate: 0.001}
eval: {episodes: 2, seed: 300000}
