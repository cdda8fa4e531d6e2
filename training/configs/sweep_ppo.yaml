# Ray Tune sweep over ppo_pinch.yaml (SB3 PPO). Every key is documented in training/sweep.py.
# 4 trials of up to 300k steps, 2 at a time on a 2-core machine; ASHA keeps the better half at
# 100k and 200k steps by evaluation success (4 min 3 s on 2 cores).
base: ppo_pinch.yaml
overrides:
  total_timesteps: 300000
  eval: {every_steps: 100000, episodes: 64, seed: 100000}
  checkpoint_every_steps: 300000
search_space:
  hyperparams:
    learning_rate: {loguniform: [0.0001, 0.001]}
    n_epochs: {choice: [5, 10]}
    gae_lambda: {uniform: [0.9, 0.98]}
num_samples: 4
seed: 0
cpus_per_trial: 1
asha: {grace_period_steps: 100000, reduction_factor: 2}
