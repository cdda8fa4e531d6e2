# A smoke-test configuration of a residual policy on the scripted grasp, with memory and an
# asymmetric critic (tests use it).
algo: ppo
seed: 0
n_envs: 2
num_threads: 1
total_timesteps: 1024
env_kwargs: {tier: hard}
residual: {scale: 0.2, smoothing: 0.5, history: 3, deploy_smoothing: 0.9}
policy: asymmetric
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
hyperparams: {n_steps: 256, batch_size: 256, n_epochs: 1}
eval: {every_steps: 512, episodes: 2, seed: 100000}
checkpoint_every_steps: 512
