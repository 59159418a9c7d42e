# Named sweeps of notebooks/dqn_object_search.py, run with
#   roughnav sweep dqn_object_search --name gamma [--profile quick] [--backend local|ray]
# Every point executes the whole notebook (both agents, the profile's seeds) at one gamma.
sweeps:
  gamma:
    profile: quick
    grid:
      gamma: [0.9, 0.95, 0.99]  # Figs. 14 and 17 (the paper's values are not legible; 0.99 is Table 2's)
    jobs: 1                     # one point at a time ...
    cpus_per_point: 2           # ... training its agents two at a time
  gamma_paper:
    profile: paper              # 150k steps, 5 seeds: about 3 x the paper notebook's wall time
    grid:
      gamma: [0.9, 0.95, 0.99]
    jobs: 1
    cpus_per_point: 2
  # The readings of the episode rules (issue #18), one field at a time, the others at the
  # adopted reading (100 steps per can, cans anywhere, 0.36 s, the paper's reward):
  readings:
    profile: quick
    grid:
      step_limit: [episode, target]                # Sec. 4 read per episode (literal) or per can
    jobs: 1
    cpus_per_point: 2
  readings_spawn:
    profile: quick
    grid:
      target_spawn: [arena, box, near]             # "random location"; ROBOTIS +-2 m; within 2 m
    jobs: 1
    cpus_per_point: 2
  # readings_reward: the rule for adopting other reward constants than the paper's, written
  # (session 17, 15:18 UTC, the commit of this line) before its robotis4 point finished and before any
  # validation run: adopt robotis4 only if DDQN trained on validation seeds 100-102 under it
  # has fewer than 0.2 collisions per episode, at least 100 cans per 100 episodes and fewer
  # collisions per episode than under the paper's constants on the same seeds, all on
  # evaluation seeds 7000 + 10 x seed (5 x 100 episodes each, no notebook run uses them).
  # This sweep's points (the notebook's seeds and test episodes) show, they do not choose.
  # (The package applies this rule: roughnav.papers.dqn_object_search.sweeps.REWARD_RULE.)
  readings_reward:
    profile: quick
    grid:
      reward_constants: [paper, robotis1, robotis4]  # +-100; ROBOTIS stage 1; stage 4
    jobs: 1
    cpus_per_point: 2
  # The reward scale of the TD targets (issue #18, the learner): 1 is the paper's rewards as
  # they are under the Huber loss; 0.01 the config's choice (made on validation seeds 100-102):
  learner:
    profile: quick
    grid:
      reward_scale: [1.0, 0.01]
    jobs: 1
    cpus_per_point: 2
