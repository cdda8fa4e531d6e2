# A smoke-test sweep (tests use it): 2 trials (a grid of two learning rates) of train.py's tiny config.
base: tiny.yaml
overrides: {total_timesteps: 1024}
search_space:
  hyperparams:
    learning_rate: {grid: [0.0003, 0.001]}
num_samples: 1
seed: 0
cpus_per_trial: 1
asha: {grace_period_steps: 512, reduction_factor: 2}
