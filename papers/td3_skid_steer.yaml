paper_id: td3_skid_steer
citation: >-
  Júnior, Cerqueira, Conceição, Ribeiro. "TD3-Based Deep Reinforcement Learning for
  Skid-Steering Robot Navigation in Multi-Scale Environments." Applying the goal-driven method
  of Cimurs, Suh and Lee, IEEE RA-L 7(2):730-737, 2022 (public code:
  reiniscimurs/DRL-robot-navigation).
claims:
  # Each claim carries its rule, written before any run (schema: roughnav/verdicts.py).
  # `metric` names the estimate the notebook supplies. The Husky in B is the paper's tested
  # model (Sec. V-B); claim 1 of the paper (TD3 drives the Husky to goals without collisions,
  # Sec. V) is judged by the transfer claims in B.
  - id: converges_B
    text: Training converges in environment B (20 x 20 m, denser, about 8 h).
    source: "Sec. V-A, Figs. 6-8, Table I"
    paper: "converged"
    rule:
      metric: q_change_B
      measure: >-
        change of the average Q between the last two fifths of training over its magnitude,
        |Q5 - Q4| / max(|Q5|, 1), per seed trained in B (analysis.converged's q_change)
      comparison: at_most
      value: 0.1
      tolerance: 0.0
      reason: >-
        the analysis's convergence criterion (the average Q moves by at most 10 % between the
        last two fifths of training), the same bar in every environment and without slack, so
        that one outcome cannot pass both as converged in B and C and as not converged in A
  - id: converges_C
    text: Training converges in environment C (14 x 14 m, narrow passages, about 26 h).
    source: "Sec. V-A, Figs. 6-8, Table I"
    paper: "converged"
    rule:
      metric: q_change_C
      measure: >-
        change of the average Q between the last two fifths of training over its magnitude,
        |Q5 - Q4| / max(|Q5|, 1), per seed trained in C (analysis.converged's q_change)
      comparison: at_most
      value: 0.1
      tolerance: 0.0
      reason: >-
        the analysis's convergence criterion (the average Q moves by at most 10 % between the
        last two fifths of training), the same bar in every environment and without slack, so
        that one outcome cannot pass both as converged in B and C and as not converged in A
  - id: not_converged_A
    text: >-
      Training does not converge in the sparse, large environment A (24 x 28 m, 14 h): its Q
      values and critic loss keep fluctuating.
    source: "Sec. V-A, Figs. 6-8, Table I"
    paper: "not converged"
    rule:
      metric: q_change_A
      measure: >-
        change of the average Q between the last two fifths of training over its magnitude,
        |Q5 - Q4| / max(|Q5|, 1), per seed trained in A (analysis.converged's q_change)
      comparison: at_least
      value: 0.1
      tolerance: 0.0
      reason: >-
        the analysis's convergence criterion (the average Q moves by at most 10 % between the
        last two fifths of training), the same bar in every environment and without slack, so
        that one outcome cannot pass both as converged in B and C and as not converged in A
  - id: table1_values
    text: >-
      At the end of training Q max, Q avg and the critic loss are those of Table I (A: -76.2,
      -229.8, 256.4; B: 140.1, 73.8, 142.1; C: 114.3, 32.2, 99.1).
    source: "Table I"
    rule:
      comparison: not_tested
      not_tested: >-
        Q values and the critic loss scale with the discount factor, the reward's sum over an
        episode and how time-outs are bootstrapped; the paper states none of them (Cimurs' code
        uses gamma 0.99999, ours 0.97), so a match or a mismatch of these numbers would mean
        nothing; convergence, which does not depend on the scale, is judged by the three
        claims above
  - id: transfer_success_A
    text: The model trained in B reaches the goal in environment A.
    source: "Sec. V-B, Figs. 9-11"
    paper: "reached (trajectories shown, no rate)"
    rule:
      metric: transfer_success_A
      measure: success rate of the Husky model trained in B over fresh test goals in A
      comparison: at_least
      value: 0.9
      tolerance: 0.05
      reason: >-
        the paper shows example trajectories, not a rate; 'reaches the goal' is read as at
        least 9 goals in 10, with 0.05 slack for a test whose size it does not state
  - id: transfer_collision_A
    text: The model trained in B drives in environment A without collisions.
    source: "Sec. V-B, Figs. 9-11"
    paper: "no collisions (trajectories shown, no rate)"
    rule:
      metric: transfer_collision_A
      measure: share of the test episodes of the Husky model trained in B in A that end in a collision
      comparison: at_most
      value: 0.05
      tolerance: 0.05
      reason: >-
        the paper shows example trajectories, not a rate; 'without collisions' is read as at
        most 1 episode in 20, with 0.05 slack for a test whose size it does not state
  - id: transfer_success_B
    text: The model trained in B reaches the goal in environment B.
    source: "Sec. V-B, Figs. 9-11"
    paper: "reached (trajectories shown, no rate)"
    rule:
      metric: transfer_success_B
      measure: success rate of the Husky model trained in B over fresh test goals in B
      comparison: at_least
      value: 0.9
      tolerance: 0.05
      reason: >-
        the paper shows example trajectories, not a rate; 'reaches the goal' is read as at
        least 9 goals in 10, with 0.05 slack for a test whose size it does not state
  - id: transfer_collision_B
    text: The model trained in B drives in environment B without collisions.
    source: "Sec. V-B, Figs. 9-11"
    paper: "no collisions (trajectories shown, no rate)"
    rule:
      metric: transfer_collision_B
      measure: share of the test episodes of the Husky model trained in B in B that end in a collision
      comparison: at_most
      value: 0.05
      tolerance: 0.05
      reason: >-
        the paper shows example trajectories, not a rate; 'without collisions' is read as at
        most 1 episode in 20, with 0.05 slack for a test whose size it does not state
  - id: transfer_success_C
    text: The model trained in B reaches the goal in environment C.
    source: "Sec. V-B, Figs. 9-11"
    paper: "reached (trajectories shown, no rate)"
    rule:
      metric: transfer_success_C
      measure: success rate of the Husky model trained in B over fresh test goals in C
      comparison: at_least
      value: 0.9
      tolerance: 0.05
      reason: >-
        the paper shows example trajectories, not a rate; 'reaches the goal' is read as at
        least 9 goals in 10, with 0.05 slack for a test whose size it does not state
  - id: transfer_collision_C
    text: The model trained in B drives in environment C without collisions.
    source: "Sec. V-B, Figs. 9-11"
    paper: "no collisions (trajectories shown, no rate)"
    rule:
      metric: transfer_collision_C
      measure: share of the test episodes of the Husky model trained in B in C that end in a collision
      comparison: at_most
      value: 0.05
      tolerance: 0.05
      reason: >-
        the paper shows example trajectories, not a rate; 'without collisions' is read as at
        most 1 episode in 20, with 0.05 slack for a test whose size it does not state
  - id: skid_steer_harder
    text: >-
      Skid-steer slip makes the action-to-motion map depend on latent ICR coordinates, a harder
      problem for TD3 than a differential drive.
    source: "Sec. III-A (argued, not measured)"
    paper: "argued, not measured"
    rule:
      metric: success_diffdrive_minus_husky_B
      measure: >-
        test success in B of an ideal differential drive of the Husky's size minus that of the
        Husky, the same task, budget and seeds
      comparison: greater
      tolerance: 0.05
      reason: >-
        5 goals in 100 is the smallest gap that counts as 'harder'; the paper argues it and
        gives no number, and with no bar above 0 a tie could never fail
  - id: pauses_near_goal
    text: >-
      The robot sometimes pauses near the goal before arriving, collecting the proximity and
      heading reward.
    source: "Sec. V-A"
    paper: "in some cases"
    rule:
      metric: pause_share
      measure: >-
        share of the tested model's successful test episodes in its training world that spend
        more than 1 s beyond a straight drive's 0.5 s within 1 m of the goal
      comparison: at_least
      value: 0.1
      tolerance: 0.05
      reason: >-
        'in some cases' is read as at least 1 episode in 10, with 0.05 slack as the paper
        gives no count
setup:
  simulator: {value: "ROS + Gazebo, RViz; PyTorch TD3, TensorBoard", source: "Sec. III-C"}
  robot: {value: "Clearpath Husky UGV (skid-steer), Velodyne VLP-16 lidar, wheel odometry", source: "Sec. I, III-B"}
  kinematics: {value: "ICR model of Mandow et al.: velocities = A (v_l, v_r); chi = L / (x_ICRr - x_ICRl), e = (x_ICRr + x_ICRl) / (x_ICRr - x_ICRl)", source: "eqs. 2-5"}
  state: {value: "24 = 20 lidar distances (360 deg scan downsampled) + goal distance and angle + previous (v, omega)", source: "Sec. III-B"}
  action: {value: "two tanh outputs a1, a2 in [-1, 1]; v = v_max a1, omega = omega_max a2", source: "eqs. 7, 10"}
  actor: {value: "24 -> 800 -> 600 -> 2, ReLU, tanh output", source: "Sec. III-B, Fig. 1"}
  critics: {value: "twin, 26 (state + action) -> 800 -> 600 -> 1", source: "Sec. III-B, Fig. 2"}
  algorithm: {value: "TD3: clipped double Q (target eq. 6), delayed policy updates, target policy smoothing; actor loss eq. 8, critic loss eq. 9", source: "Sec. III-B"}
  reward: {value: "+100 goal; -100 collision; else 1/d + cos(theta) + v - |omega|", source: "eq. 11"}
  thresholds: {value: "goal within 0.5 m; collision within 0.7 m of an obstacle", source: "Sec. III-D"}
  goals: {value: "Gaussian around the start pose, sampling radius increased across episodes", source: "Sec. III-E"}
  episodes: {value: "end on the goal, a collision or a step limit; replay buffer, soft target updates", source: "Sec. III-E"}
  environments: {value: "A 24 x 28 m sparse; B 20 x 20 m denser; C 14 x 14 m narrow passages; static; no hollow or thin objects", source: "Sec. III-C, Figs. 3-5"}
  transfer_test: {value: "the model trained in B, tested in A, B and C", source: "Sec. V-B"}
  unstated_cimurs_defaults: {value: "batch 40, gamma 0.99999, tau 0.005, policy noise 0.2 clipped at 0.5, policy delay 2, buffer 1e6, exploration noise 1 -> 0.1 over 500k steps, 500-step episodes (time-out not terminal), gradient steps after each episode = its length, 0.1 s control period, v in [0, 1] m/s, omega in [-1, 1] rad/s", source: "Cimurs' code (TD3/train_velodyne_td3.py, velodyne_env.py)"}
reported:
  table1:
    A: {time_h: 14, q_max: -76.2, q_avg: -229.8, loss: 256.4, converged: false, source: "Table I"}
    B: {time_h: 8, q_max: 140.1, q_avg: 73.8, loss: 142.1, converged: true, source: "Table I"}
    C: {time_h: 26, q_max: 114.3, q_avg: 32.2, loss: 99.1, converged: true, source: "Table I"}
  transfer: {value: "the B model reached the goal without collisions in A, B and C", source: "Sec. V-B, Figs. 9-11"}
  pause_near_goal: {value: "in some cases the robot pauses near the goal before reaching it", source: "Sec. V-A"}
