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
    # Does training longer close the gap to the paper's 100 %? The whole notebook (both
    # variants, the profile's seeds) at the quick stage-(b) length and at three times it.
    profile: quick
    grid:
      steps_stage_b: [40000, 120000]
    jobs: 1                     # one point at a time ...
    cpus_per_point: 2           # ... training its agents two at a time
