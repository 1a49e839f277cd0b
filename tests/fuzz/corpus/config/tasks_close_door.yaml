# Close the Door (docs/design.md §5): the two hands pull the handles of an open double door
# together; a hand pays when it touches the door off its handle while a leaf moves.
# Episodes of 250 control steps at 60 Hz, 256 envs as the reference runs them (MSH marl_cfg).
env:
  num_envs: 256        # the reference: 256
  substeps: 2          # 60 Hz control; 6 for 20 Hz
  reward: reference
  cost: paper
iterations: 1000
checkpoint_every: 100
