# Not a paper: the runner's end-to-end example. Paper facts files follow the same schema.
paper_id: example_rollout
citation: >-
  None. This notebook exercises the workbook's machinery (papermill, results folder, run.json,
  summary) and is removed once the paper notebooks replace it.
claims:
  - A uniformly random policy on CartPole-v1 keeps the pole up for about 22 steps on average.
setup:
  env: {value: CartPole-v1, source: "gymnasium classic control"}
  policy: {value: uniform random, source: "our choice"}
reported:
  mean_return: {value: 22.0, source: "folklore; about 22 for a random CartPole policy"}
