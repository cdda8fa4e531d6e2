# Ray Tune sweep over ppo_pinch.yaml (SB3 PPO). Every key is documented in training/sweep.py.
# 8 trials of up to 600k steps, 2 at a time on a 2-core machine; ASHA halves them at 200k, 400k.
base: ppo_pinch.yaml
overrides:
  total_timesteps: 600000
  eval: {every_steps: 200000, episodes: 64, seed: 100000}
  checkpoint_every_steps: 600000
search_space:
  hyperparams:
    learning_rate: {loguniform: [0.0001, 0.001]}
    n_epochs: {choice: [5, 10]}
    gae_lambda: {uniform: [0.9, 0.98]}
num_samples: 8
seed: 0
cpus_per_trial: 1
asha: {grace_period_steps: 200000, reduction_factor: 2}
