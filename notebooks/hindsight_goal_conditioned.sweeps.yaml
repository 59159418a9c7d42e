# Named sweeps of notebooks/hindsight_goal_conditioned.py, run with
#   roughnav sweep hindsight_goal_conditioned --name goal_data [--profile quick]
# Every point executes the whole notebook; a point whose runs match the profile's own adopts
# its models (the notebook's stages are cached runs).
sweeps:
  goal_data:
    profile: quick
    grid:
      goal_data: [both, policy]   # the goal model fitted on random + planner drives, or the planner's only
    jobs: 1
    cpus_per_point: 2
  seeds_paper:
    profile: paper                # H = 16, K = 256, 8,000 gradient steps a fit: hours
    grid:
      seed: [0, 1, 2, 3, 4]
    jobs: 1
    cpus_per_point: 2
