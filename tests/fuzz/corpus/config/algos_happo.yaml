# HAPPO (Kuba et al. 2022; docs/design.md §6.3): the unsafe baseline, sequential
# clipped updates with the product of the earlier agents' ratios; costs are ignored (but
# logged). The reference's hyperparameters (MSH marl_cfg/happo/config.yaml): a rollout of 75
# steps and a critic step size of 5e-4.
train:
  rollout: 75
  ppo_epochs: 5
  gamma: 0.96
  gae_lambda: 0.95
  clip: 0.2
  entropy_coef: 0
  cost_limit: 25   # not used by the update; drawn on the cost curves
network:
  actor_lr: 5.0e-4
  critic_lr: 5.0e-4
  max_grad_norm: 10
  huber_delta: 10
  value_clip: 0.2
