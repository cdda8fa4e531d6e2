# A smoke-test configuration of train_rllib.py (tests use it): one small PPO iteration.
seed: 0
num_env_runners: 2
num_envs_per_env_runner: 2
num_threads: 1
torch_threads: 1
total_timesteps: 256
env_kwargs: {}
observation_filter: true
normalize_reward: {gamma: 0.99}
training: {train_batch_size_per_learner: 256, minibatch_size: 128, num_epochs: 1, use_kl_loss: false, grad_clip: 0.5}
model: {fcnet_hiddens: [32, 32], vf_share_layers: false, free_log_std: true, log_std_init: -1.5, orthogonal_init: true}
eval: {every_steps: 256, episodes: 4, seed: 100000}
checkpoint_every_iterations: 1
