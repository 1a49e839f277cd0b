# Hand Over (docs/design.md §5): hand 0 throws the egg to hand 1; costs per agent when a joint
# of its hand passes its group bound (docs/design.md §5.5).
# Episodes of 75 control steps at 60 Hz. The reference runs 1024 envs (MSH marl_cfg); the CPU
# default below trades batch size for more updates in a short budget.
env:
  num_envs: 256        # the reference: 1024
  substeps: 2          # 60 Hz control; 6 for 20 Hz
  reward: reference
  cost: paper
iterations: 3900       # 8 M env-steps: MACPAO catches in more than half of the episodes by about 6 M
checkpoint_every: 100
