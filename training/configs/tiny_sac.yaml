# A smoke-test configuration of SAC (tests use it): a few hundred steps.
algo: sac
seed: 0
n_envs: 2
num_threads: 1
total_timesteps: 600
env_kwargs: {}
normalize: {norm_obs: true, norm_reward: false, clip_obs: 10.0, gamma: 0.99}
hyperparams: {learning_starts: 200, batch_size: 64, buffer_size: 10000, policy_kwargs: {net_arch: [64, 64]}}
eval: {every_steps: 300, episodes: 2, seed: 100000}
checkpoint_every_steps: 300
