train:
  clip: 0.1
--set network.hidden=64
--set env.num_envs=8
