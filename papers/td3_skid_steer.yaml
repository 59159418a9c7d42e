paper_id: td3_skid_steer
citation: >-
  Júnior, Cerqueira, Conceição, Ribeiro. "TD3-Based Deep Reinforcement Learning for
  Skid-Steering Robot Navigation in Multi-Scale Environments." Applying the goal-driven method
  of Cimurs, Suh and Lee, IEEE RA-L 7(2):730-737, 2022 (public code:
  reiniscimurs/DRL-robot-navigation).
claims:
  - A TD3 policy fed 20 lidar readings, the goal in polar coordinates and its previous action
    drives a skid-steering Husky to relative goals without collisions in simulation (Sec. V).
  - Training converges in environment B (20 x 20 m, about 8 h) and C (14 x 14 m, 26 h) but not
    in the sparse, large environment A (24 x 28 m, 14 h), whose Q values and critic loss keep
    fluctuating (Sec. V-A, Figs. 6-8, Table I).
  - The model trained in B reaches the goal without collision in A, B and C (Sec. V-B,
    Figs. 9-11).
  - Skid-steer slip makes the action-to-motion map depend on latent ICR coordinates, a harder
    problem for TD3 than a differential drive (Sec. III-A; argued, not measured).
  - Emergent behaviour - the robot sometimes pauses near the goal, collecting the proximity
    and heading reward before arriving (Sec. V-A).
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
