# The learners and tasks as the paper's reference code runs them (docs/design.md), for
# comparisons with it:  safehands train --config configs/presets/reference.yaml ...
# Each key names the default it replaces and the section that explains the difference. The
# reference's env counts differ from the CPU defaults on two tasks only, and a preset applies to
# every task: add --num-envs 1024 on Hand Over and Close Pen Cap (the defaults there are 256;
# Close the Door's 256 and Open Pen Cap's 128 are the reference's).
env:
  cost: reference               # the code's action-threshold costs (§5.5)
train:
  macpao_mode: code             # MACPAO as the code runs it: MAPPO-L sorted by advantage (§6.4)
  lambda_rule: reference        # SGD on lambda after every actor step (§6.6)
  lambda_lr: 1.0e-5
  proper_time_limits: false     # every episode end terminal (§6.7)
  cost_advantage_std_floor: 0   # the cost advantage divided by its batch std alone (§6.8)
network:
  hidden: 512                   # the reference's width; the CPU default is 128 (§6.1)
  reference_huber: true         # the code's one-sided Huber loss (§6.2)
