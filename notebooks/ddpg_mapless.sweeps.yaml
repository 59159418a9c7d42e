# Named sweeps of notebooks/ddpg_mapless.ipynb. Run one with
#   .venv/bin/roughnav sweep ddpg_mapless --name gamma     (or: make sweep PAPER=ddpg_mapless NAME=gamma)
# Each point is one papermill run with its own folder under
# results/ddpg_mapless/<profile>/sweeps/<name>/; options given on the command line win.
sweeps:
  gamma:
    # The discount factor around the paper's 0.99 (the authors' code), one seed a point.
    profile: quick
    grid:
      gamma: [0.9, 0.95, 0.99]
      seed: 0..1
    jobs: 2
  budget:
    # Does training longer help? The whole notebook (both variants, the profile's seeds) at
    # half the quick profile's stage-(b) length and at its full length.
    profile: quick
    grid:
      steps_stage_b: [70000, 140000]
    jobs: 1                     # one point at a time ...
    cpus_per_point: 2           # ... training its agents two at a time
  deviations:
    # What deviations 8 and 9 of the notebook contribute: the authors' speed floor at test
    # time only or always, stage (b) in the paper's corner cubes or in random layouts.
    profile: quick
    grid:
      speed_floor: [test, always]
      stage_b_world: [b, b_random]
    jobs: 1
    cpus_per_point: 2
