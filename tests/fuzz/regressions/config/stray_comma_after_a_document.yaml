seed: 1
,
