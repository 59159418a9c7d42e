paper_id: dqn_object_search
citation: >-
  Min-Fan Ricky Lee and Sharfiden Hassen Yusuf. "Mobile Robot Navigation Using Deep
  Reinforcement Learning." Processes 10(12), 2748, 2022. doi:10.3390/pr10122748
claims:
  - A DQN agent and a Double DQN agent, fed 24 laser ranges and the output of an object detector
    on an RGB-D camera, learn to search an unknown 6 x 6 m arena with static and moving obstacles
    for a target object and drive to it without collision (Sec. 3, 4).
  - Over five test runs of 100 episodes, Double DQN reaches more targets than DQN (158 against
    150 on average, +5.06 %), which the authors attribute to its smaller overestimation (Table 3).
  - A discount factor of 0.99 gives the highest average cumulative reward for both agents among
    the values tried (Figs. 14, 17).
  - DDQN's cumulative reward starts lower and takes longer to rise than DQN's, but is more
    consistent; both agents' TD errors fall with training (Figs. 12, 13, 15, 16).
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
