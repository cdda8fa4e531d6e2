# Residual PPO on the `hard` tier, as an ensemble of three seeds: each member learns a correction
# on top of the scripted grasp (tendon_env.residual) while the grasp holds the object — at most 0.5
# of each normalised action component (7.5 mm of x_d, 2.5 N of the grip force f_d,z), low-passed
# with β = 0.8 in training and β = 0.97 when evaluated and deployed, so that less sensor noise
# passes through the network into the action — with an asymmetric actor–critic (the critic also
# reads the privileged block, the actor does not); the deployed policy averages the members'
# corrections (training/ensemble.py). Each choice was made on validation seeds:
# training/policies/ppo_residual_pinch/README.md. Every key is documented in training/train.py.
algo: ppo
ensemble_seeds: [0, 1, 2]  # one member per seed, two at a time on 2 cores
n_envs: 16
num_threads: 1            # rayon threads of the simulation: one core per member
torch_threads: 1
total_timesteps: 1000000
# Force tracking weighs 3× the default, as for ppo_pinch.yaml: success wants the grip within ±20 %
# of the target.
env_kwargs: {tier: hard, w_force: 3.0, w_saturation: 1.0}
residual: {scale: 0.5, during: hold, smoothing: 0.8, deploy_smoothing: 0.97}
policy: asymmetric
normalize: {norm_obs: true, norm_reward: true, clip_obs: 10.0, gamma: 0.99}
# Small steps from the scripted grasp: a learning rate of 3e-4 and an exploration σ of 0.22
# (ppo_pinch.yaml's) made the grasp worse on `hard` (0.50 → 0.38 at 700k steps).
hyperparams:
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  learning_rate: 0.0001
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [256, 256], log_std_init: -2.0}
eval: {every_steps: 100000, episodes: 160, seed: 100000}
checkpoint_every_steps: 200000
