paper_id: dqn_object_search
citation: >-
  Min-Fan Ricky Lee and Sharfiden Hassen Yusuf. "Mobile Robot Navigation Using Deep
  Reinforcement Learning." Processes 10(12), 2748, 2022. doi:10.3390/pr10122748
claims:
  # Each claim carries its rule, written before any run (schema: roughnav/verdicts.py).
  # `metric` names the estimate the notebook supplies. Counts are per 100 test episodes, the
  # paper's test size (the notebook scales its own counts to that).
  - id: collision_free_dqn
    text: >-
      A DQN agent, fed 24 laser ranges and the output of an object detector on an RGB-D
      camera, learns to search an unknown 6 x 6 m arena with static and moving obstacles for a
      target object and drive to it without collision.
    source: "Sec. 3, 4"
    paper: "without collision (no collision rate reported)"
    rule:
      metric: collision_rate_dqn
      measure: share of DQN's test episodes that end in a collision
      comparison: at_most
      value: 0.05
      tolerance: 0.05
      reason: >-
        the paper reports no collision rate; 'without collision' is read as at most 1 episode
        in 20, with 0.05 slack for a rate it never measured
  - id: collision_free_ddqn
    text: The Double DQN agent, fed the same state, does the same without collision.
    source: "Sec. 3, 4"
    paper: "without collision (no collision rate reported)"
    rule:
      metric: collision_rate_ddqn
      measure: share of DDQN's test episodes that end in a collision
      comparison: at_most
      value: 0.05
      tolerance: 0.05
      reason: >-
        the paper reports no collision rate; 'without collision' is read as at most 1 episode
        in 20, with 0.05 slack for a rate it never measured
  - id: goals_dqn
    text: Over five test runs of 100 episodes, DQN reaches 150 targets per run on average (std 11.22).
    source: "Table 3"
    paper: "150 goals per 100 episodes (std 11.22 over 5 runs)"
    rule:
      metric: goals_per_100_dqn
      measure: DQN's targets reached per 100 test episodes, mean over seeds
      comparison: match
      value: 150
      tolerance: 10
      unit: goals
      reason: >-
        the paper's own mean is uncertain by 1.96 x 11.22 / sqrt(5) = 9.8 goals (95 %, five
        runs), rounded to 10
  - id: goals_ddqn
    text: Over five test runs of 100 episodes, Double DQN reaches 158 targets per run on average (std 10.88).
    source: "Table 3"
    paper: "158 goals per 100 episodes (std 10.88 over 5 runs)"
    rule:
      metric: goals_per_100_ddqn
      measure: DDQN's targets reached per 100 test episodes, mean over seeds
      comparison: match
      value: 158
      tolerance: 10
      unit: goals
      reason: >-
        the paper's own mean is uncertain by 1.96 x 10.88 / sqrt(5) = 9.5 goals (95 %, five
        runs), rounded to 10
  - id: ddqn_beats_dqn
    text: Double DQN reaches more targets than DQN (158 against 150 on average, '+5.06 %').
    source: "Sec. 4, Table 3"
    paper: "+0.053 (158 vs 150; the paper's '+5.06 %' is 8 / 158)"
    rule:
      metric: goals_gain_ddqn_over_dqn
      measure: (DDQN - DQN) / DQN targets per 100 test episodes, the two agents' seeds resampled independently
      comparison: greater
      value: 0.0533
      tolerance: 0.025
      reason: >-
        a gain under half the paper's 8 / 150 is not the effect the paper reports, and with no
        bar above 0 a tie could never fail
  - id: ddqn_less_overestimation
    text: The authors attribute Double DQN's advantage to its smaller overestimation of Q values.
    source: "Sec. 4"
    rule:
      comparison: not_tested
      not_tested: >-
        the paper offers it as an explanation and measures no overestimation; this notebook
        computes no Q estimates against true returns either
  - id: best_gamma_dqn
    text: A discount factor of 0.99 gives DQN the highest average cumulative reward among the values tried.
    source: "Sec. 4, Fig. 14"
    paper: "0.99 the best of those tried"
    rule:
      metric: gamma099_margin_dqn
      measure: >-
        DQN's mean cumulative reward per episode over the last quarter of training at gamma =
        0.99 minus that of the best other gamma of the gamma sweep, relative to the latter's
        magnitude
      comparison: greater
      tolerance: 0.05
      reason: >-
        a margin under 5 % is not 'the highest' at the resolution of the paper's curves, and
        with no bar above 0 a tie could never fail
  - id: best_gamma_ddqn
    text: A discount factor of 0.99 gives Double DQN the highest average cumulative reward among the values tried.
    source: "Sec. 4, Fig. 17"
    paper: "0.99 the best of those tried"
    rule:
      metric: gamma099_margin_ddqn
      measure: >-
        DDQN's mean cumulative reward per episode over the last quarter of training at gamma =
        0.99 minus that of the best other gamma of the gamma sweep, relative to the latter's
        magnitude
      comparison: greater
      tolerance: 0.05
      reason: >-
        a margin under 5 % is not 'the highest' at the resolution of the paper's curves, and
        with no bar above 0 a tie could never fail
  - id: ddqn_starts_lower
    text: DDQN's cumulative reward starts lower than DQN's.
    source: "Sec. 4, Figs. 12, 15"
    paper: "starts lower"
    rule:
      metric: early_reward_gap_ddqn_vs_dqn
      measure: >-
        (DDQN - DQN) mean cumulative reward per episode over the first quarter of training,
        relative to DQN's magnitude
      comparison: less
      tolerance: 0.1
      reason: a gap under 10 % is within the episode-to-episode noise of the curves of Figs. 12 and 15
  - id: ddqn_rises_later
    text: DDQN's cumulative reward takes longer to rise than DQN's.
    source: "Sec. 4, Figs. 12, 15"
    paper: "takes longer to rise"
    rule:
      metric: rise_delay_ddqn_minus_dqn
      measure: >-
        the training step at which the smoothed cumulative reward first reaches half its final
        level (mean over the last tenth), DDQN minus DQN, as a fraction of the training steps
      comparison: greater
      tolerance: 0.05
      reason: a shift under 5 % of training is within the smoothing window of the curves
  - id: ddqn_more_consistent
    text: DDQN's cumulative reward is more consistent than DQN's.
    source: "Sec. 4, Figs. 12, 15"
    paper: "more consistent"
    rule:
      metric: late_reward_spread_ddqn_vs_dqn
      measure: >-
        (DDQN - DQN) standard deviation of the cumulative reward per episode over the last
        quarter of training, relative to DQN's
      comparison: less
      tolerance: 0.1
      reason: a spread less than 10 % smaller is not 'more consistent' in curves as noisy as Figs. 12 and 15
  - id: td_error_falls_dqn
    text: DQN's TD error falls with training.
    source: "Sec. 4, Fig. 13"
    paper: "falls"
    rule:
      metric: td_error_change_dqn
      measure: >-
        DQN's mean TD error over the last quarter of training minus that over the first quarter
        after learning starts, relative to the latter
      comparison: less
      tolerance: 0.1
      reason: a fall under 10 % of the early level is within the noise of the curves in Figs. 13 and 16
  - id: td_error_falls_ddqn
    text: DDQN's TD error falls with training.
    source: "Sec. 4, Fig. 16"
    paper: "falls"
    rule:
      metric: td_error_change_ddqn
      measure: >-
        DDQN's mean TD error over the last quarter of training minus that over the first
        quarter after learning starts, relative to the latter
      comparison: less
      tolerance: 0.1
      reason: a fall under 10 % of the early level is within the noise of the curves in Figs. 13 and 16
setup:
  simulator: {value: "ROS Kinetic + Gazebo; Stable Baselines (TensorFlow) DQN class", source: "Sec. 3.6"}
  robot: {value: "TurtleBot with a laser range finder and an RGB-D camera", source: "Sec. 3.5"}
  arena: {value: "6 x 6 m indoor, static and dynamic obstacles", source: "Sec. 4, Fig. 7"}
  target: {value: "a Coke can at a random location", source: "Sec. 3.3, 3.4"}
  detector: {value: "SSD MobileNet V2, customised to the Coke can", source: "Sec. 3.3"}
  linear_velocity: {value: 0.15, unit: m/s, source: "Sec. 3.4 (2)"}
  actions: {value: "5: angular velocity -1.5, -0.75, 0, 0.75, 1.5 rad/s", source: "Table 1, Fig. 3"}
  state: {value: "29 = 24 laser values + detector confidence + goal distance + goal angle + nearest-obstacle distance + angle", source: "eq. 7"}
  state_before_detection: {value: "confidence 0, goal distance 5 m, goal angle 0", source: "Sec. 3.4 (1)"}
  detection_thresholds: {value: "assume a goal at confidence >= 0.70; discard it if confidence has not exceeded 0.85 within 1 m of it", source: "Sec. 3.4 (1)"}
  pixel_to_position: {value: "X = d x / z, Y = d y / z, Z = d", source: "eqs. 14-16"}
  reward: {value: "0 before detection; +500 on detection; then R = R_d R_theta with theta = pi/2 + a pi/8 + phi (- pi/4 in the ROBOTIS code), R_theta = 5 (1 - 4|0.5 - frac(0.25 + theta/2pi)|), R_d = 2^(D_c/D_g)", source: "Sec. 3.4 (3), eqs. 10-13"}
  episode: {value: "ends on a collision or after 100 steps; restart at (0, 0); after reaching the target the robot continues with a new one", source: "Sec. 4"}
  gamma: {value: 0.99, source: "Table 2"}
  buffer_size: {value: 1000000, source: "Table 2"}
  batch_size: {value: 64, source: "Table 2"}
  training_steps: {value: 150000, source: "Table 2"}
  learning_rate: {value: 0.0005, source: "Table 2"}
  epsilon: {value: "1 -> 0.02, linear, annealing factor 0.1", source: "Table 2, eq. 9"}
  target_update: {value: "every 500 steps", source: "Table 2"}
  network: {value: "MLP, 2 hidden layers of 64 (the Stable Baselines default)", source: "Sec. 3.6"}
  training_time: {value: "about 15 h for 150,000 steps (Intel i7-9750H, GTX 1650)", source: "Sec. 4"}
reported:
  goals_dqn_mean: {value: 150, source: "Table 3"}
  goals_dqn_std: {value: 11.22, source: "Table 3"}
  goals_dqn_max: {value: 163, source: "Table 3"}
  goals_ddqn_mean: {value: 158, source: "Table 3"}
  goals_ddqn_std: {value: 10.88, source: "Table 3"}
  goals_ddqn_max: {value: 171, source: "Table 3"}
  ddqn_gain: {value: 0.0506, source: "Sec. 4, Table 3: 'DDQN outperforms DQN by 5.06 %'"}
  best_gamma: {value: 0.99, source: "Figs. 14, 17"}
