# MACPO (Gu et al. 2023; docs/design.md §6.5): per agent one CPO step in its policy's
# parameter space (conjugate gradient on the Fisher-vector product, the dual step, a
# backtracking line search inside the KL trust region). The reference's hyperparameters (MSH
# marl_cfg/macpo/config.yaml); the critics take one Adam step per iteration.
train:
  rollout: 8
  gamma: 0.96
  gae_lambda: 0.95
  cost_limit: 25
  kl_threshold: 0.016
  cpo_fraction: 0.27
  line_search_steps: 10
  cg_iterations: 10
network:
  critic_lr: 5.0e-3
  max_grad_norm: 10
  huber_delta: 10
  value_clip: 0.2
