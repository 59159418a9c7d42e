# Named sweeps of notebooks/a3c_rough_terrain.py, run with
#   roughnav sweep a3c_rough_terrain --name budget [--profile quick] [--backend local|ray]
# Every point executes the whole notebook at one training budget; the point at the profile's
# own budget adopts the profile's trained agents.
sweeps:
  learner:
    profile: quick
    grid:
      train_conv: [true, false]      # the paper's whole network trained, or quick's fixed branches
    jobs: 1
    cpus_per_point: 2
  budget:
    profile: quick
    grid:
      total_steps: [60000, 240000]   # quick's budget, and four times it
    jobs: 1                          # one point at a time ...
    cpus_per_point: 2                # ... its two workers on the two cores
  seeds_paper:
    profile: paper                   # 9 workers, 4.6M steps, 84 x 84 inputs: for many cores
    grid:
      seed: [0, 1, 2, 3, 4]
    jobs: 1
    cpus_per_point: 9
