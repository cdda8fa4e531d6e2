# RLlib PPO (new API stack) on the native Pinch-v1 vector env. Every key is documented in
# training/train_rllib.py. The same rollout size, minibatch, epochs, network and task weights
# as ppo_pinch.yaml (SB3): 2 EnvRunners × 8 envs × 256 steps = 4096 steps per iteration.
seed: 0
num_env_runners: 2
num_envs_per_env_runner: 8
num_threads: 1            # rayon threads per EnvRunner: each runner has one CPU
torch_threads: 1
total_timesteps: 1200000
env_kwargs: {w_force: 3.0, w_saturation: 1.0, object_size_range_m: [0.0085, 0.014]}
observation_filter: true  # RLlib's MeanStdFilter (SB3 run: VecNormalize)
training:
  train_batch_size_per_learner: 4096
  minibatch_size: 1024
  num_epochs: 10
  lr: 0.0003
  gamma: 0.99
  lambda_: 0.95
  clip_param: 0.2
  entropy_coeff: 0.0
  # Returns are not normalised (no VecNormalize): values reach a few hundred, so the value
  # loss is not clipped.
  vf_clip_param: 100000.0
# Separate policy and value networks and a state-independent log std, as SB3's MlpPolicy. With
# RLlib's default shared encoder the unnormalised value loss swamped the policy: 0.20 success at
# 400k steps, against 0.93 for SB3.
model: {fcnet_hiddens: [256, 256], fcnet_activation: tanh, vf_share_layers: false, free_log_std: true}
eval: {every_steps: 200000, episodes: 160, seed: 100000}
checkpoint_every_iterations: 20
