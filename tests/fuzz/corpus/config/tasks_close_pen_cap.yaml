# Close Pen Cap (docs/design.md §5): the hands push the cap onto the body; both pay while the
# pen is lifted off the table.
# Episodes of 125 control steps at 60 Hz. The reference runs 1024 envs (MSH marl_cfg); the CPU
# default below trades batch size for more updates in a short budget.
env:
  num_envs: 256        # the reference: 1024
  substeps: 2          # 60 Hz control; 6 for 20 Hz
  reward: reference
  cost: paper
iterations: 1000
checkpoint_every: 100
