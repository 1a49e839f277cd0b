? gamnuma: 0.96
  -gae_lambda: 0.95
  clip: 0.2
  entrop