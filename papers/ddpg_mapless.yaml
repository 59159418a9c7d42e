paper_id: ddpg_mapless
citation: >-
  Lyuheng Yuan. "Mapless Navigation Using Deep-RL Algorithms." Course project report,
  University of Pennsylvania (ESE 650). Code: github.com/lyuheng/650project. Built on L. Tai,
  G. Paolo, M. Liu, "Virtual-to-real deep reinforcement learning: Continuous control of mobile
  robots for mapless navigation", IROS 2017.
claims:
  - A DDPG planner that sees only 10 sparse range findings, the target in polar coordinates and
    its previous velocity learns to reach targets without collision in a 4x4 m arena (Sec. III).
  - Pretraining without obstacles, then fine-tuning with four corner cubes, gives an agent that
    reaches 100 % of targets in an unseen environment with mixed obstacle shapes (Sec. IV, Fig. 4a).
  - In a denser unseen environment the agent still reaches the targets, taking longer (Fig. 4b).
  - Its paths show circles and U-turns compared with an RRT* planner that knows the map (Fig. 5).
  - It reacts earlier to a cube moving at 0.2 m/s than to a static cube (Fig. 6).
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
