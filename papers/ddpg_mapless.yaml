paper_id: ddpg_mapless
citation: >-
  Lyuheng Yuan. "Mapless Navigation Using Deep-RL Algorithms." Course project report,
  University of Pennsylvania (ESE 650). Code: github.com/lyuheng/650project. Built on L. Tai,
  G. Paolo, M. Liu, "Virtual-to-real deep reinforcement learning: Continuous control of mobile
  robots for mapless navigation", IROS 2017.
claims:
  # Each claim carries its rule, written before any run (schema: roughnav/verdicts.py).
  # `metric` names the estimate the notebook supplies; deviations a run uses (the speed floor,
  # stage (b)'s random layouts) are passed by the notebook from its config.
  - id: learns_training_world
    text: >-
      A DDPG planner that sees only 10 sparse range findings, the target in polar coordinates
      and its previous velocity learns to reach targets without collision in the 4 x 4 m
      fine-tuning arena with four corner cubes.
    source: "Sec. III; Sec. IV ('after the robot can reach the target quickly without colliding')"
    paper: "reaches the targets without colliding (no number)"
    rule:
      metric: success_b
      measure: success rate (targets reached / attempted) of the curriculum agent in world (b), the four corner cubes
      comparison: at_least
      value: 0.9
      tolerance: 0.05
      reason: >-
        the paper gives no number for its training world, so 'reaches the target without
        colliding' is read as at least 9 targets in 10; 0.05 slack for a test whose size the
        paper does not state
  - id: success_unseen1
    text: >-
      Pretraining without obstacles, then fine-tuning among four corner cubes, gives an agent
      that reaches 100 % of targets in an unseen environment with mixed obstacle shapes at
      random positions.
    source: "Sec. IV, Figs. 4a and 5b ('agent can reach target with 100% accuracy')"
    paper: "1.00 (one test, no seed or target count given)"
    rule:
      metric: success_unseen1
      measure: success rate of the curriculum agent over fresh targets in unseen env 1
      comparison: match
      value: 1.0
      tolerance: 0.05
      reason: >-
        the paper reports one unrepeated test of unstated size; 1 target in 20 is the most its
        '100 %' can be read to allow
  - id: success_unseen2
    text: >-
      In a denser unseen environment, with more obstacles and narrower paths, the agent still
      reaches the targets eventually.
    source: "Sec. IV, Fig. 4b ('the robot can reach the target eventually')"
    paper: "reaches the targets eventually (no number)"
    rule:
      metric: success_unseen2
      measure: success rate of the curriculum agent over fresh targets in unseen env 2 (250 steps per target)
      comparison: at_least
      value: 0.9
      tolerance: 0.05
      reason: >-
        the paper gives no number; 'reaches the target eventually' is read as at least 9 targets
        in 10, with 0.05 slack for a test whose size it does not state
  - id: slower_unseen2
    text: In the denser unseen environment reaching a target takes longer than in unseen env 1.
    source: "Sec. IV, Fig. 4b ('although it will take longer time')"
    paper: "longer (no number)"
    rule:
      metric: time_unseen2_minus_unseen1_s
      measure: >-
        mean time to reach a target in unseen env 2 minus that in unseen env 1, reached targets
        only, curriculum agent (the two worlds' seeds resampled as independent groups)
      comparison: greater
      tolerance: 0.5
      unit: s
      reason: >-
        half a second is about 10 % of the 4-5 s a straight 2-2.5 m drive takes at 0.5 m/s; a
        smaller slowdown is not 'taking longer'
  - id: loops_vs_rrt
    text: >-
      The agent's paths show circles and U-turns where an RRT* planner that knows the map
      drives straight.
    source: "Sec. IV, Fig. 5 ('we can see some circles or U-turns from the trajectories')"
    paper: "some circles or U-turns (no number)"
    rule:
      metric: path_ratio_ddpg_over_rrt
      measure: >-
        DDPG's detour over RRT*'s (each driven length over the straight line to the 0.5 m disc),
        over the Fig. 5 targets both reached
      comparison: at_least
      value: 1.2
      tolerance: 0.05
      reason: >-
        one U-turn at the TurtleBot's 1 m turning radius (0.5 m/s over 0.5 rad/s) adds about
        3 m to a 2-4 m path, so paths with some circles or U-turns are, on average, at least
        20 % longer than RRT*'s; 0.05 slack for RRT*'s own detours at its planning budget
  - id: fig6_turns_earlier
    text: >-
      The agent's angular velocity changes earlier for a cube moving at 0.2 m/s than for a
      static cube at the same place ahead: it detects the motion and diverts in advance.
    source: "Sec. IV, Fig. 6a"
    paper: "the angular velocity changes ahead of the static case"
    rule:
      metric: omega_lead_s
      measure: >-
        reaction time of the angular velocity to the static cube minus that to the moving cube,
        the cube starting at the same place, over several start poses and seeds (reaction: the
        first step the command departs from the obstacle-free run's by more than 0.1,
        normalised)
      comparison: greater
      tolerance: 0.2
      unit: s
      reason: >-
        a lead under two control periods (0.2 s at 10 Hz) is within the measurement's one-step
        resolution, not an earlier reaction
  - id: fig6_slows_longer
    text: >-
      Facing the moving cube the agent also slows down for longer than facing the static one,
      as it has not yet decided on a path.
    source: "Sec. IV, Fig. 6b ('agent slows down for longer time')"
    paper: "slows down for longer"
    rule:
      metric: slow_time_moving_minus_static_s
      measure: >-
        time the linear velocity stays below the obstacle-free run's (by more than 0.1,
        normalised) with the moving cube minus with the static cube, the same starts and seeds
      comparison: greater
      tolerance: 0.2
      unit: s
      reason: >-
        as for the angular velocity, a difference under two control periods (0.2 s at 10 Hz)
        is within the measurement's one-step resolution
  - id: avoids_moving_cube
    text: >-
      Updating its velocity at a high rate, the agent avoids collision with an obstacle moving
      as slowly as 0.2 m/s.
    source: "Sec. IV, after Fig. 6 ('we infer that it can avoid collision with moving obstacles')"
    paper: "avoids collision (inferred, no number)"
    rule:
      metric: collision_rate_moving
      measure: share of the Fig. 6 probe runs with the moving cube that end in a collision, over start poses and seeds
      comparison: at_most
      value: 0.05
      tolerance: 0.05
      reason: >-
        the paper infers it and gives no rate; 'avoids collision' is read as at most 1 run in
        20, with 0.05 slack for a rate it never measured
setup:
  robot: {value: "TurtleBot (differential drive)", source: "Sec. III, Gazebo"}
  arena: {value: "4 x 4 m with walls", source: "Sec. III-A"}
  max_linear_velocity: {value: 0.5, unit: m/s, source: "Sec. III-A"}
  max_angular_velocity: {value: 0.5, unit: rad/s, source: "Sec. III-A"}
  state: {value: "10 range findings (0, 1) + polar target + previous (v, omega)", source: "Sec. III-A, III-B"}
  actor_output: {value: "sigmoid for v, tanh for omega", source: "Sec. III-B"}
  network: {value: "as Tai et al. (3 x 512 dense)", source: "Sec. III-B, Fig. 1"}
  reward: {value: "+120 arrive (d < c_d); -100 collision (min range < c_o); else 500 (d_{t-1} - d_t)", source: "Sec. III-C"}
  range_normalisation: {value: 3.5, unit: m, source: "code, environment.py"}
  collision_range_c_o: {value: 0.2, unit: m, source: "code, environment.py"}
  arrive_distance_c_d: {value: 0.2, unit: m, source: "code, environment.py (training; 0.5 m when testing)"}
  episode_steps: {value: 250, source: "code, ddpg_stage_1.py"}
  ddpg: {value: "buffer 1e5, batch 64, gamma 0.99, tau 0.001, Adam 1e-4", source: "code"}
  exploration: {value: "Gaussian, variance 1 held 50k steps, then x0.9999 every 5 steps", source: "code, ddpg_stage_1.py"}
  curriculum: {value: "(a) no obstacles, then (b) four cubes at the corners", source: "Sec. IV, Fig. 2"}
  evaluation_worlds: {value: "unseen env 1 (mixed shapes, random positions), unseen env 2 (more obstacles, narrower), moving cube 0.2 m/s", source: "Sec. IV, Figs. 4, 6"}
reported:
  success_unseen1: {value: 1.0, source: "Sec. IV: 'agent can reach target with 100% accuracy' (no seed or trial count given)"}
  unseen2_reached_eventually: {value: true, source: "Sec. IV: 'reach the target eventually although it will take longer'"}
  reacts_earlier_to_moving: {value: true, source: "Fig. 6"}
