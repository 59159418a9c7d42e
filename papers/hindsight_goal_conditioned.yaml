paper_id: hindsight_goal_conditioned
citation: >-
  Travis Manderson, Juan Camilo Gamboa Higuera, Stefan Wapnick, Jean-François Tremblay, Florian
  Shkurti, David Meger, Gregory Dudek. "Self-Supervised, Goal-Conditioned Policies for
  Navigation in Unstructured Environments." IEEE/RSJ IROS 2020. No public code.
claims:
  # Each claim carries its rule, written before any run (schema: roughnav/verdicts.py).
  # Terrain shares are per test drive (the share of its steps in each measured class), a
  # two-level bootstrap over seeds and drives; every drive is on a fresh terrain.
  - id: smooth_on_policy
    text: Driving with the learned terrain model, the vehicle spends 80.13 % of its steps on smooth terrain.
    source: "Table I"
    paper: "0.8013"
    rule:
      metric: smooth_on_policy
      measure: >-
        share of a test drive's steps whose measured class (IMU RMS thresholded) is smooth,
        stage-1 planner (K-shooting MPC over the terrain model)
      comparison: match
      value: 0.8013
      tolerance: 0.1
      reason: >-
        the paper's simulated world is not described and ours has the paper's random-row
        shares by construction; ten points leaves room for the composition and for a
        labelling threshold of our own
  - id: smooth_gain
    text: On-policy driving finds smooth terrain far more often than random driving (80.13 against 32.86 %).
    source: "Table I"
    paper: "+0.4727"
    rule:
      metric: smooth_gain
      measure: >-
        smooth share of the stage-1 planner minus that of random steering, the same test
        terrains, the two groups resampled independently
      comparison: greater
      value: 0.4727
      tolerance: 0.2
      reason: >-
        a gain under 20 points is not the tripling the paper reports over random driving;
        with no bar a tie could never fail
  - id: medium_on_policy
    text: On-policy, 8.47 % of the steps are on medium terrain.
    source: "Table I"
    paper: "0.0847"
    rule:
      metric: medium_on_policy
      measure: share of a test drive's steps measured medium, stage-1 planner
      comparison: match
      value: 0.0847
      tolerance: 0.1
      reason: as smooth_on_policy
  - id: rough_on_policy
    text: On-policy, 11.22 % of the steps are on rough terrain.
    source: "Table I"
    paper: "0.1122"
    rule:
      metric: rough_on_policy
      measure: share of a test drive's steps measured rough, stage-1 planner
      comparison: match
      value: 0.1122
      tolerance: 0.1
      reason: as smooth_on_policy
  - id: collision_on_policy
    text: On-policy, collisions are rare (0.18 % of the steps).
    source: "Table I"
    paper: "0.0018"
    rule:
      metric: collision_on_policy
      measure: >-
        share of a test drive's steps measured as the obstacle class: a bump, or (since
        session 16, when a stalled buggy's steps were found counted smooth) a stall, stage-1
        planner
      comparison: at_most
      value: 0.0018
      tolerance: 0.005
      reason: >-
        a collision ends our drive, so a drive holds at most one: half a percent of the
        steps of slack is about one collision in two of our longest drives
  - id: collision_reduction
    text: On-policy driving collides less often than random driving (0.18 against 2.45 %).
    source: "Table I"
    paper: "-0.0227"
    rule:
      metric: collision_reduction
      measure: >-
        collision share of the stage-1 planner minus that of random steering, the same test
        terrains, the groups resampled independently
      comparison: less
      value: -0.0227
      tolerance: 0.005
      reason: the smallest reduction that counts is half a percent of the steps
  - id: random_smooth
    text: Random driving spends 32.86 % of its steps on smooth terrain.
    source: "Table I"
    paper: "0.3286"
    rule:
      metric: random_smooth
      measure: share of a random-steering test drive's steps measured smooth
      comparison: match
      value: 0.3286
      tolerance: 0.1
      reason: >-
        our terrains are generated with the paper's random-row shares, so this checks the
        world and the labels rather than a learner; ten points as for the on-policy row
  - id: accuracy_h1
    text: The terrain model predicts the next step's class with 78 % accuracy.
    source: "Sec. IV (real data, about 8,000 training steps)"
    paper: "0.78"
    rule:
      metric: accuracy_h1
      measure: >-
        accuracy of the most likely class one step ahead on held-out random drives (terrains
        the fit never saw), per seed
      comparison: match
      value: 0.78
      tolerance: 0.1
      reason: >-
        the paper measures on its real data and we on simulated drives, whose class balance
        differs; ten points
      deviations:
        - simulated held-out drives, where the paper measures on real data
  - id: accuracy_falls_with_horizon
    text: Prediction accuracy falls from 78 % one step ahead to 60 % sixteen steps ahead.
    source: "Sec. IV"
    paper: "-0.18 (0.78 to 0.60)"
    rule:
      metric: accuracy_drop
      measure: >-
        accuracy at the longest horizon H minus accuracy one step ahead, held-out random
        drives, per seed (H is the profile's horizon)
      comparison: less
      value: -0.18
      tolerance: 0.02
      reason: >-
        a fall of under two points is no fall; the size of the paper's (18 points over 16
        steps) depends on the horizon, which the quick profile halves
      deviations:
        - simulated held-out drives, where the paper measures on real data
  - id: waypoints_reached
    text: The goal-conditioned policy drives through a series of 8 waypoints (Fig. 6).
    source: "Sec. IV, Fig. 6"
    paper: "8 of 8 (one run shown)"
    rule:
      metric: waypoints_reached
      measure: >-
        share of the 8 waypoints of a run reached (within 1 m) by the hindsight-relabelled
        goal-conditioned planner, successive distances drawn as the paper's divided by 5
      comparison: at_least
      value: 0.75
      tolerance: 0.0
      reason: >-
        the paper shows one run reaching all 8; we ask 6 of 8 on average over runs on fresh
        terrains, the bar of the issue that asked for this notebook
  - id: keeps_smooth_preference
    text: >-
      Goal-conditioned, the vehicle still prefers smooth terrain: it inherits the terrain
      model's behaviour.
    source: "Sec. IV, Fig. 5"
    rule:
      metric: goal_smooth_gain
      measure: >-
        smooth share along waypoint runs of the goal-conditioned planner minus that of a
        controller steering straight at the waypoint (same waypoints and terrains)
      comparison: greater
      tolerance: 0.05
      reason: the paper gives no number; five points of smooth ground is the least that counts
  - id: hindsight_beats_final_goal
    text: >-
      Relabelling with goals from the trajectory's own future (hindsight) is what teaches
      the model to reach goals.
    source: "Sec. III-D (the method's premise; the paper reports no ablation)"
    rule:
      metric: hindsight_gain
      measure: >-
        waypoint share reached by the planner trained with hindsight goals minus that of the
        same model trained only on each trajectory's end as the goal
      comparison: greater
      tolerance: 0.1
      reason: one waypoint in ten is the least that counts
  - id: plans_in_real_time
    text: The planner replans at every control step on board.
    source: "Sec. III-B, III-C"
    paper: "every step (no time given)"
    rule:
      metric: plan_time_s
      measure: >-
        wall time of one planning step (K sequences scored in one batched forward pass), test
        drives, one torch thread of this machine's CPU
      comparison: at_most
      value: 0.3333
      tolerance: 0.0
      unit: s
      reason: real time means within the control period, one IMU window (20 samples at 60 Hz)
  - id: underwater
    text: Underwater, 4 runs of 10 waypoints reached 8, 7, 7 and 10.
    source: "Sec. IV"
    rule:
      comparison: not_tested
      not_tested: there is no underwater simulator in this workbook
setup:
  vehicle: {value: "1:5 scale RC buggy: drive motor, steering servo; forward camera, IMU, lidar used only as a bump sensor; RTK GPS and Kalman-filtered pose", source: "Sec. III-C, Fig. 3"}
  labels: {value: "RMS linear acceleration over 20 IMU samples at 60 Hz, thresholded into terrain classes; bump = obstacle class |C| - 1", source: "Sec. III-A, III-C"}
  model: {value: "last four images -> conv encoder -> initial LSTM state; the LSTM reads H steering actions and predicts each future step's class probabilities; cross-entropy with L2", source: "Sec. III-A, Fig. 2 (after Kahn et al.)"}
  planner: {value: "randomised K-shooting: K random action sequences scored by the expected class reward over the horizon (smooth best, obstacle zero); first action of the best applied; replanned every step", source: "Sec. III-B"}
  hindsight: {value: "drive the stage-1 policy recording relative pose; sample a trajectory and step, associate a bounded future step as the goal; tuples (s_i, g_i, a_i)", source: "Sec. III-D"}
  goal_model: {value: "relative waypoint through a fully connected layer multiplied into the conv features; predicts the distance between a candidate action sequence and the recorded one; plan picks the best", source: "Sec. III-E"}
  simulation: {value: "Table I measured in simulation; successive waypoints drawn with mean about 28 m and std about 13 m; Fig. 6 shows 8 waypoints", source: "Sec. IV, Table I, Fig. 6"}
  real_data: {value: "accuracy 78 % (horizon 1) to 60 % (horizon 16) after about 8,000 training steps on a relatively small real dataset", source: "Sec. IV"}
reported:
  table1:
    on_policy: {smooth: 0.8013, medium: 0.0847, rough: 0.1122, collision: 0.0018, source: "Table I"}
    random: {smooth: 0.3286, medium: 0.2242, rough: 0.4227, collision: 0.0245, source: "Table I"}
  accuracy: {value: "78 % at horizon 1 to 60 % at horizon 16, real data", h1: 0.78, h16: 0.60, source: "Sec. IV"}
  waypoint_distance_m: {value: "successive waypoints about 28 m apart (std about 13 m)", mean: 28, std: 13, source: "Sec. IV"}
  underwater: {value: "4 runs of 10 waypoints reached 8, 7, 7 and 10", runs: [8, 7, 7, 10], waypoints: 10, source: "Sec. IV"}
