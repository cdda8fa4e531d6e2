# RLlib PPO (new API stack) on the native Pinch-v1 vector env. Every key is documented in
# training/train_rllib.py. The same rollout size, minibatch, epochs, network, task weights and
# PPO loss as ppo_pinch.yaml (SB3): 2 EnvRunners × 8 envs × 256 steps = 4096 steps per iteration.
# It reaches 0.944 at 800k and 0.969 at 1M steps (SB3: 0.988, 1.000; results/rllib_vs_sb3/). The
# "200k:" figures below are the evaluation success at 200k steps with that one key undone
# (160 validation episodes, one seed each; with every key as here: 0.481).
seed: 0
num_env_runners: 2
num_envs_per_env_runner: 8
num_threads: 1            # rayon threads per EnvRunner: each runner has one CPU
torch_threads: 1
total_timesteps: 1000000
env_kwargs: {w_force: 3.0, w_saturation: 1.0, object_size_range_m: [0.0085, 0.014]}
observation_filter: true  # RLlib's MeanStdFilter (SB3 run: VecNormalize)
normalize_reward: {gamma: 0.99}  # as SB3's VecNormalize(norm_reward=True); 200k: 0.375 without
training:
  train_batch_size_per_learner: 4096
  minibatch_size: 1024
  num_epochs: 10
  lr: 0.0003
  gamma: 0.99
  lambda_: 0.95
  clip_param: 0.2
  entropy_coeff: 0.0
  use_kl_loss: false      # SB3's PPO has no KL term (RLlib's default adds one, kl_coeff 0.2); 200k: 0.363 with
  vf_loss_coeff: 0.5      # SB3's vf_coef; 200k: 0.319 at RLlib's default 1.0
  grad_clip: 0.5          # SB3's max_grad_norm (global norm); 200k: 0.356 without
  vf_clip_param: 100000.0 # SB3 does not clip the value loss
# Separate policy and value networks and a state-independent log std, as SB3's MlpPolicy, and
# SB3's initialisation (tendon_env.rllib_module.SB3InitPPOModule): orthogonal weights, log σ
# starting at −1.5 (σ ≈ 0.22; RLlib starts at σ = 1, most of it clipped on a [−1, 1] box).
# 200k: 0.244 without orthogonal_init; without both keys 0.000 at 200k and 0.156 at 400k.
model:
  fcnet_hiddens: [256, 256]
  fcnet_activation: tanh
  vf_share_layers: false
  free_log_std: true
  log_std_init: -1.5
  orthogonal_init: true
eval: {every_steps: 200000, episodes: 160, seed: 100000}
checkpoint_every_iterations: 20
