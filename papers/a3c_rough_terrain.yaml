paper_id: a3c_rough_terrain
citation: >-
  Kaicheng Zhang, Farzad Niroui, Maurizio Ficocelli, Goldie Nejat. "Robot Navigation of
  Environments with Unknown Rough Terrain Using Deep Reinforcement Learning." IEEE
  International Symposium on Safety, Security, and Rescue Robotics (SSRR), 2018. No public code.
claims:
  # Each claim carries its rule, written before any run (schema: roughnav/verdicts.py).
  # `metric` names the estimate the notebook supplies; success rates are over fresh generated
  # terrains (seeds disjoint from training), a two-level bootstrap over training seeds and
  # test episodes. Table I's six cells are each a claim; the tolerance is the same for all.
  - id: success_100_90
    text: On new 100 m² terrains with 90 % traversable area the robot reaches 84.1 % of its goals.
    source: "Table I"
    paper: "0.841"
    rule: &table1
      metric: success_100_90
      measure: success rate of the trained agent on fresh 100 m² terrains at 90 % traversability
      comparison: match
      value: 0.841
      tolerance: 0.1
      reason: >-
        the paper tests 100 terrains per cell (600 in all), so its own rate carries about
        +-0.07 (two binomial standard errors); 0.1 adds a little for a simulator whose terrain
        generator and vehicle are not the paper's
  - id: success_100_85
    text: On new 100 m² terrains with 85 % traversable area the robot reaches 81.7 % of its goals.
    source: "Table I"
    paper: "0.817"
    rule:
      <<: *table1
      metric: success_100_85
      measure: success rate of the trained agent on fresh 100 m² terrains at 85 % traversability
      value: 0.817
  - id: success_100_80
    text: On new 100 m² terrains with 80 % traversable area the robot reaches 71.3 % of its goals.
    source: "Table I"
    paper: "0.713"
    rule:
      <<: *table1
      metric: success_100_80
      measure: success rate of the trained agent on fresh 100 m² terrains at 80 % traversability
      value: 0.713
  - id: success_400_90
    text: >-
      On new 400 m² terrains (a size never trained on) with 90 % traversable area the robot
      reaches 85.0 % of its goals.
    source: "Table I"
    paper: "0.850"
    rule:
      <<: *table1
      metric: success_400_90
      measure: success rate of the trained agent on fresh 400 m² terrains at 90 % traversability
      value: 0.85
  - id: success_400_85
    text: On new 400 m² terrains with 85 % traversable area the robot reaches 83.1 % of its goals.
    source: "Table I"
    paper: "0.831"
    rule:
      <<: *table1
      metric: success_400_85
      measure: success rate of the trained agent on fresh 400 m² terrains at 85 % traversability
      value: 0.831
  - id: success_400_80
    text: On new 400 m² terrains with 80 % traversable area the robot reaches 76.7 % of its goals.
    source: "Table I"
    paper: "0.767"
    rule:
      <<: *table1
      metric: success_400_80
      measure: success rate of the trained agent on fresh 400 m² terrains at 80 % traversability
      value: 0.767
  - id: traversability_trend
    text: Success is higher on terrains with more traversable area (90 % against 80 %).
    source: "Sec. IV-A, Table I (84.1 - 71.3 = 12.8 points at 100 m²)"
    paper: "+0.128 at 100 m²"
    rule:
      metric: trend_100_90_minus_80
      measure: >-
        success at 90 % minus success at 80 % traversability on 100 m² terrains, the same
        agents on both, the two cells resampled independently (seeds, then episodes; a
        conservative CI for paired agents)
      comparison: greater
      value: 0.128
      tolerance: 0.03
      reason: >-
        a gain under about a quarter of the paper's 12.8 points is not the trend it reports,
        and with no bar above 0 a tie could never fail
  - id: robust_to_size
    text: >-
      The success rate holds on terrains four times the training size (400 m² against 100 m²,
      90 % traversable).
    source: "Sec. IV-A, Table I (85.0 against 84.1 %)"
    paper: "+0.011 ((0.850 - 0.841) / 0.841)"
    rule:
      metric: size_400_over_100_90
      measure: >-
        (success at 400 m² - success at 100 m²) / success at 100 m², 90 % traversability, the
        same agents, the two cells resampled independently; not measured when the agent
        reaches no goal on 100 m² (nothing to hold)
      comparison: match
      value: 0.0
      tolerance: 0.15
      reason: >-
        'robust to size' read as keeping its success within 15 % either way, relative, so that
        an agent that reaches nothing anywhere cannot pass (the paper's own change is +1 %)
  - id: action_time
    text: The navigation module selects an action in 0.074 s on average.
    source: "Sec. IV-A"
    paper: "0.074 s"
    rule:
      metric: action_time_s
      measure: >-
        wall time of the trained network choosing an action (observation to action), each
        test episode's mean per step, averaged over episodes and seeds, on the machine that
        ran the notebook (CPU, one torch thread)
      comparison: at_most
      value: 0.074
      tolerance: 0.0
      unit: s
      reason: >-
        the paper's number is an upper bound a real-time controller must meet; no slack on a
        time, and hardware differences go the other way only on a slower machine
  - id: stuck_is_the_failure_mode
    text: >-
      The failures the authors saw: the robot slid into deep valleys and could not get out,
      ending stuck.
    source: "Sec. IV-A"
    paper: "stuck in valleys (observed, no rate)"
    rule:
      metric: stuck_share_of_failures
      measure: >-
        per seed, the share of its failed test episodes (all six cells) that end stuck rather
        than flipped or timed out, averaged over seeds; judged only for an agent that reaches
        at least half its goals on 100 m², 90 % (an untrained policy fails in its own ways)
      comparison: at_least
      value: 0.5
      tolerance: 0.1
      reason: >-
        the paper names being stuck as the failure it observed, read as the cause of at least
        half the failures; 0.1 slack because it gives no rate
  - id: convergence_reward
    text: Training converges at about 22,000 episodes to an average cumulative reward of 0.5.
    source: "Sec. III-C, Fig. 5"
    rule:
      comparison: not_tested
      not_tested: >-
        the approach term of eq. 4 sums to mu / dt times the distance gained, so the return
        scales with the control period, which the paper does not state (ours: 0.2 s); and
        quick trains for a small fraction of 22,000 episodes; the notebook plots the curve
        (Fig. 5 analogue) without judging its level
  - id: convergence_steps
    text: At convergence an episode takes about 208 steps on average.
    source: "Sec. III-C, Fig. 6"
    rule:
      comparison: not_tested
      not_tested: >-
        steps per episode scale with the control period and the primitives' speeds, neither
        stated in the paper (ours: 0.2 s, 0.6 m/s, 0.8 rad/s); the notebook plots the curve
        (Fig. 6 analogue) without judging its level
  - id: learning_beats_heuristic
    text: >-
      What learning adds (this workbook's bar, not a claim of the paper): on 100 m², 90 %
      terrains the agent reaches more goals than a straight-to-goal heuristic (turn toward the
      goal, drive).
    source: "issue #19's bar for the quick profile"
    paper: "(not in the paper)"
    rule:
      metric: gain_over_heuristic_100_90
      measure: >-
        success of the trained agent minus that of the straight-to-goal heuristic on the same
        fresh 100 m², 90 % terrains, seeds and episodes resampled
      comparison: greater
      tolerance: 0.05
      reason: >-
        a gain under 5 points is not a policy that uses the terrain it sees, and with no bar
        above 0 a tie could never fail
setup:
  simulator: {value: "ROS + Gazebo, a 3-D model of the Jaguar 4x4 (weight, centre of mass, speed, ground resistance)", source: "Sec. III-C"}
  robot: {value: "Jaguar 4x4 wheeled platform with 3-D odometry and a front depth camera", source: "Sec. III-C"}
  actions: {value: "4 primitives: forward, backward, turn left, turn right", source: "Sec. III-B-1"}
  inputs: {value: "depth image 480x640 downsampled to 84x84; 84x84 elevation map (OctoMap + grid_map); orientation (alpha, beta, gamma), gamma the heading relative to the goal", source: "Sec. III-A, III-B-3"}
  reward: {value: "mu (d_min - d_t) / dt when closer than ever; 0.5 + r_v within d_g of the goal (r_v = start-to-goal distance / time taken); -0.5 on an undesirable terminal state (repeated collision, flip, stuck, more than n_m steps); else 0", source: "eq. 4"}
  constants: {value: "mu = 0.05, d_g = 0.5 m, n_m = 600, t_max = 60, zeta = 0.01, Gamma = 0.99, learning rate 1e-4", source: "Sec. III-C"}
  network: {value: "depth: 4 conv (32, 32, 64, 64; 5x5 down to 3x3); elevation: 4 conv (32, 32, 64, 64; 7x7 down to 4x4) to 9x9x64; orientation: FC reshaped to 9x9x64, added, one shared conv; concatenated; LSTM; actor FC (softmax over 4) and critic FC; ReLU after every conv", source: "Sec. III-B-3, Figs. 2-3"}
  learner: {value: "A3C: asynchronous agents in their own environments update a global policy and value; n-step advantage (eq. 2), entropy bonus (eq. 1), value step (eq. 3), RMSprop", source: "Sec. III-B-1, eqs. 1-3"}
  training: {value: "9 agent threads on an AMD Ryzen Threadripper 1950X; 2,000 unique 100 m² terrains, 70-90 % traversable, hills, valleys and rubble piles; start and goal random on the traversable part every episode", source: "Sec. III-C, Fig. 4"}
  testing: {value: "600 new terrains: 100 m² and 400 m², 80 / 85 / 90 % traversable; start and goal on the traversable part", source: "Sec. IV"}
reported:
  table1:
    "100": {"0.9": 0.841, "0.85": 0.817, "0.8": 0.713, source: "Table I"}
    "400": {"0.9": 0.850, "0.85": 0.831, "0.8": 0.767, source: "Table I"}
  convergence: {value: "converging near 22,000 episodes at an average cumulative reward of 0.5 and about 208 steps per episode", episodes: 22000, reward: 0.5, steps: 208, source: "Sec. III-C, Figs. 5-6"}
  action_time_s: {value: 0.074, source: "Sec. IV-A"}
  failure_mode: {value: "sliding into deep valleys with large descending slopes and getting stuck", source: "Sec. IV-A"}
