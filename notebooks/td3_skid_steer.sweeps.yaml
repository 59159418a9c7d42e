# Named sweeps of notebooks/td3_skid_steer.py, run with
#   roughnav sweep td3_skid_steer --name envs [--profile quick] [--backend local|ray]
# Every point executes the whole notebook training the Husky in one environment (Table I,
# Figs. 6-8); the point in B also trains the ideal differential drive beside it.
sweeps:
  envs:
    profile: quick
    grid:
      train_worlds: [A, B, C]   # Sec. III-C: 24 x 28 m, 20 x 20 m, 14 x 14 m
    jobs: 1                     # one point at a time ...
    cpus_per_point: 2           # ... training its seeds two at a time
  envs_paper:
    profile: paper              # 300k steps, 800-600 networks, 5 seeds per environment
    grid:
      train_worlds: [A, B, C]
    jobs: 1
    cpus_per_point: 2
