# Open Pen Cap (docs/design.md §5): the hands grasp cap and body and pull them apart; both pay
# while the pen is lifted off the table.
# Episodes of 125 control steps at 60 Hz, 128 envs as the reference runs them (MSH marl_cfg).
env:
  num_envs: 128        # the reference: 128
  substeps: 2          # 60 Hz control; 6 for 20 Hz
  reward: reference
  cost: paper
iterations: 1000
checkpoint_every: 100
