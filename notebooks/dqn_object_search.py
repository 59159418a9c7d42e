# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Searching for a target object with DQN and Double DQN
#
# *Min-Fan Ricky Lee & Sharfiden Hassen Yusuf, "Mobile Robot Navigation Using Deep
# Reinforcement Learning", Processes 10(12):2748, 2022.*
#
# **The claim.** A TurtleBot with a laser range finder and an RGB-D camera must find a Coke
# can somewhere in a 6 × 6 m room with static and moving obstacles, then drive to it. An
# object detector turns camera frames into a confidence and a position; a Q-learning agent
# turns 24 laser ranges, that confidence and the goal's polar coordinates into one of five
# turn rates. Trained for 150,000 steps, Double DQN reaches more cans than DQN over five test
# runs of 100 episodes (158 against 150, "+5.06 %", Table 3), and a discount factor of 0.99 is
# the best of those tried for both agents (Figs. 14, 17).
#
# *Where this notebook writes.* Run here (`make lab`), it writes to
# `results/dqn_object_search/lab/`, a scratch folder git ignores, and never over the committed
# results; `roughnav reproduce` runs it headlessly into `results/dqn_object_search/<profile>/`
# with a run record.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # training seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"gamma": 0.95}
out_dir = "../results/dqn_object_search/lab"  # where figures, tables, agents and metrics go
solutions = False  # True: the instructor's answers fill in every exercise

# %% [markdown]
# ## 1. The setup, as the paper states it

# %%
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from roughnav import exercises, registry, sweep_merge, verdicts
from roughnav.envs import object_search as search
from roughnav.evaluation import interval_estimate
from roughnav.experiment import AGENTS_DIR, MODEL_FILE, load_episodes, run_all
from roughnav.papers.dqn_object_search import (
    analysis,
    collisions,
    evaluate,
    figures,
    oracle,
    sweeps,
    train,
)
from roughnav.papers.dqn_object_search.config import AGENTS, reading_of
from roughnav.paths import RESULTS_DIR, sweep_folder
from roughnav.plotting import save_figure, use_style
from roughnav.replay import flat_episode
from roughnav.results import save_table, write_metrics

use_style()
pd.set_option("display.max_colwidth", None)  # every table in full, never "..."
out = Path(out_dir)
paper = registry.get("dqn_object_search")
facts = paper.facts()
config = registry.resolve("dqn_object_search", profile, seeds, overrides)
deviations = analysis.profile_deviations(config.to_dict())
paper.setup_table()

# %% [markdown]
# Our configuration for this profile — every field with its source:

# %%
config.table()

# %% [markdown]
# ### How we read the garbled equations
#
# The extracted eqs. 10–13 are damaged; the issue points to the ROBOTIS TurtleBot3 DQN stage
# reward, which they follow. What `roughnav.envs.object_search` implements, per step:
#
# * **Signs.** Yaw is counter-clockwise positive (ROS). Action 0 turns *left* at +1.5 rad/s,
#   action 4 right at −1.5 rad/s. Table 1 lists action 0 as −1.5 rad/s while Fig. 3 calls it
#   "left (−90°)": the paper counts clockwise positive. φ is the assumed goal's bearing in the
#   robot frame, positive to the left.
# * **Heading term (eqs. 10–11).** θ = π/2 + a·π/8 + φ − π/4 and
#   R_θ = 5·(1 − 4·|0.5 − frac(0.25 + θ/2π)|): +5 for the action that turns the robot onto the
#   goal, 0 a quarter turn off, −5 facing away. (The paper's eq. 10 lacks the −π/4 of the
#   code; without it the best action would be shifted by two.)
# * **Distance factor (eq. 12).** R_d = 2^(D_c/D_g), D_c the current and D_g the initial
#   distance to the assumed goal, as in the ROBOTIS code: 2 at the start, falling towards 1
#   as the robot closes in. The paper's case analysis ("> 2 when D_c < D_g") describes the
#   inverse ratio 2^(D_g/D_c), which is unbounded at the goal; we keep the code's bounded form.
# * **R = R_d · R_θ (eq. 13)** while a goal is assumed; **0** while searching; **+500** on the
#   first step with the can detected (confidence ≥ 0.70) and assumed as the goal, once per
#   can; **+100** on reaching the can (within 0.2 m; the episode goes on and a new can
#   appears); **−100** on a collision (ends the episode).
# * **What we leave out.** The issue mentions ±100 for approaching, moving away or colliding,
#   from the paper's Fig. 5 ("linear direction illustration"), whose content the extracted
#   text does not carry: it states no rule. We give +100 on arrival and −100 on a collision —
#   the ROBOTIS stages' terminal rewards at the paper's ±100 — and no per-step ±100 for
#   approaching or moving away, which would swamp eqs. 10–13 (at most ±20 a step).

# %%
print(search.SearchReward.__doc__)
pd.DataFrame(
    [
        {
            "goal bearing φ (deg)": deg,
            **{f"a={a}": search.heading_reward(a, math.radians(deg)) for a in range(5)},
        }
        for deg in (90, 45, 0, -45, -90, 180)
    ]
).round(2)  # rewards of at most ±5, to the cent

# %% [markdown]
# ### Deviations from the paper
#
# 1. **Simulator.** PyBullet with a kinematic TurtleBot-sized disc (radius 0.105 m) instead of
#    Gazebo/ROS. The control period is 0.36 s: unstated, but the paper's 150,000 steps took
#    about 15 h of real-time Gazebo, 0.36 s a step.
# 2. **Detector.** The pretrained SSD MobileNet V2 cannot be downloaded here. Training uses a
#    geometric detector (`roughnav.sim.sensors.GeometricDetector`): the can is seen when it is
#    inside the camera's 90° field of view, 0.5–5 m away and not occluded (one ray test); its
#    confidence falls with distance and bearing, plus Gaussian noise of std 0.05. With that
#    model a goal is assumed (0.70) only within about 3.0 m on the optical axis and confirmed
#    (0.85) within about 2.2 m: the can has to be searched for. Section 5 checks it against a
#    pixel detector that renders the RGB-D camera and segments the red can (eqs. 14–16 for the
#    position). An unconfirmed detection already within 1 m assumes nothing (it would be
#    discarded at once), so a goal never flickers between assumed and discarded.
# 3. **World.** The paper shows its arena only in Fig. 7: ours keeps its ingredients (6 × 6 m,
#    four static obstacles, two obstacles moving at 0.1 m/s, start at the origin), not its
#    exact geometry. The can is a 66 × 122 mm red cylinder at a random free spot ≥ 1 m from
#    the robot.
# 4. **State units.** The state is in physical units (m, rad), as the ROBOTIS code feeds it;
#    the nearest-obstacle "angle" is the bearing of the shortest beam (ROBOTIS passes its
#    index).
# 5. **Learner.** stable-baselines3 (PyTorch) instead of Stable Baselines (TensorFlow), with
#    Table 2's values; what Table 2 leaves out takes SB2's DQN defaults (one gradient step
#    per environment step, 1000 random steps first, Huber loss, gradient norm clipped at 10).
#    SB2's DQN class runs Double DQN *by default* (`double_q=True`) with a dueling MLP
#    (`dueling=True`); the paper does not say whether its "DQN" turned either off. `dqn`
#    bootstraps from the target network's max, `ddqn` lets the online network choose (eq. 3,
#    `roughnav.agents.dqn.DoubleDQN`); both are plain MLPs unless `dueling` is set (SB2's
#    head, `roughnav.agents.dqn.DuelingDQNPolicy`; judged for quick on validation seeds in
#    section 6, and the config table says which this run used). **Reward scale**: the TD
#    targets use the rewards times 0.01 (`reward_scale`), see section 2.
# 6. **Budget.** `paper` trains 150,000 steps per agent on 5 seeds. `quick` trains both agents
#    on the seeds and at the step count its config table shows; ε anneals over the same first
#    10 % of training, so the schedule keeps its shape.
# 7. **Seeds and test runs.** The paper trains one agent of each kind; we train several
#    seeds and give each the paper's protocol (five test runs of 100 episodes). Every claim is
#    judged in section 7 by the rule it carries in `papers/dqn_object_search.yaml`, on a 95 % CI
#    that resamples the seeds and then the episodes within each seed (method and n beside it).
# 8. **Episode rules.** The paper does not say from when its 100-step limit counts, where new
#    cans appear, whether a can survives a reset, or how long a step lasts. We read the limit
#    per can (an episode ends on a collision or when the current can is not reached within
#    100 steps; we cut episodes at 1000 steps), cans anywhere free, drawn anew at each reset,
#    0.36 s a step: the oracle ceilings below say why, and section 6 trains the other readings.
#
# The deviations of this profile's config from the paper's, which every verdict names:

# %%
print("\n".join(f"- {d}" for d in deviations) or "- none: this is the paper's budget")

# %% [markdown]
# ### Which reading of the episode rules can reach Table 3? Oracle ceilings
#
# The paper's counts are high: 150 and 158 cans per 100 test episodes, 171 in the best run.
# Before any learning, we ask what a robot with the paper's actions (0.15 m/s, five yaw
# rates) could reach at all under each reading of what Sec. 4 leaves open:
#
# * **the step limit**: 100 steps from the episode start (`episode`), or 100 steps to reach
#   *the current* can, the count starting again after each can (`target`: Sec. 4 ends an
#   episode when the robot "does not reach the target object location within 100 time-step
#   limits", and after a can it "will continue from the last state");
# * **where a new can appears**: anywhere free in the arena (`arena`, the paper's "random
#   location"), within ±2 m of the origin (`box`, the ROBOTIS stage 4 extent), or within 2 m
#   of the robot (`near`), always at least 1 m from it;
# * **the control period**: 0.36 s (15 h for 150,000 steps) or 0.2 s (the laser's 5 Hz, at
#   which the ROBOTIS code steps).
#
# Two scripted searchers drive a ghost robot (obstacles neither stop nor penalise it;
# `roughnav.papers.dqn_object_search.oracle`): `perfect` knows where the can is from the first
# step, so no agent can do better; `detector` knows only what our detector reports, turns on
# the spot until it sees something and drives to four scan points in turn. The rule, fixed
# before the oracle ran: **a reading is ruled out when the perfect searcher's 95 % CI lies
# below the paper's best test run (171)**. Under `target` an episode of a robot that never
# fails would not end; we cut it at 1000 steps, which makes such a count a lower bound.

# %%
oracle_specs = oracle.run_specs(config, out / AGENTS_DIR)
run_all(oracle_specs)
ceilings = oracle.load_ceilings(oracle_specs)
counts = ["goals_per_100", "ci_low", "ci_high"]  # whole cans per 100 episodes
save_table(ceilings.astype({c: float for c in counts}).round(0).astype({c: int for c in counts}),
           out, "oracle_ceilings")  # fmt: skip
fig = figures.plot_ceilings(ceilings, analysis.PAPER_TABLE3)
save_figure(fig, out, "oracle_ceilings")
plt.show()
adopted, literal = reading_of(config), search.SearchReading()
display(
    ceilings.pivot(index="reading", columns="searcher", values="goals_per_100")
    .reindex(list(oracle.READINGS))[list(oracle.KNOWLEDGE)]
    .assign(ruled_out=ceilings.groupby("reading")["ruled_out"].first())
    .round(0)
)
Markdown(oracle.ceilings_sentence(ceilings, adopted, literal))

# %% [markdown]
# **The reading we adopt** (the config's `step_limit`, `target_spawn`, `keep_target`,
# `control_dt`, `reward_constants`) is the one the paper's own sentence names: the 100 steps
# are the time allowed to reach *the target*, and reaching it lets the robot go on. Under the
# literal reading a learned searcher, which must find the can and avoid the obstacles, has to
# beat the scripted detector searcher's count by the margin the sentence above gives to reach
# the paper's. We adopt `target` with the paper's `arena` spawn, 0.36 s and the paper's
# reward; the can is drawn anew at every reset (the paper says the robot restarts at the
# origin and is silent on the can). The other readings are trained in the `readings` sweep
# (section 6).

# %% [markdown]
# ## 2. Train DQN and Double DQN
#
# Each (agent, seed) trains in its own process; a finished run is loaded, not retrained.

# %%
specs = train.run_specs(config, out / AGENTS_DIR)
records = run_all(specs)
cost = analysis.training_cost(records, config.total_steps)
save_table(cost, out, "training_cost")
display(cost.round({"wall_s": 1, "steps_per_s": 1}))
Markdown(analysis.cost_sentence(cost))

# %% [markdown]
# ### Figs. 12/15 and 13/16 analogues: average cumulative reward and TD error
#
# The paper averages over the last 100 episodes ("over 100 batch size"); so do we, with the
# mean and the min–max band over seeds. The TD error is the mean |y − Q(s, a)| of the
# gradient steps taken during each episode.

# %%
episodes = load_episodes(specs)
curves = analysis.training_curves(episodes, window=100)
binned = analysis.bin_curves(curves, config.total_steps)
fig = figures.plot_training(binned)
save_figure(fig, out, "fig12_13_15_16_training")
plt.show()
trained = evaluate.RunData(episodes, config.to_dict())
Markdown(figures.training_caption(analysis.claims_per_seed(trained), binned))

# %% [markdown]
# ### The reward scale: a choice made on validation seeds
#
# With the paper's rewards as they are (+500 on a detection, +100 on arrival, −100 on a
# collision, up to ±10 a step of heading term), most TD errors lie far above 1, where the
# Huber loss of SB3's DQN (and of SB2's, which the paper used) is linear: every sample pulls
# on the Q-network with the same force whatever its error, so the Q-values fit something
# nearer the median than the mean of the returns, and rare large rewards and penalties count
# for little. In our first quick runs under the adopted reading, cans per training episode
# peaked in the middle of training and then fell. We tried three remedies on DDQN alone, at
# this budget, on validation seeds 100–102 that no notebook run uses: rewards × 0.01 in the
# targets (most errors then fall in the loss's quadratic part), time-outs stored as terminal
# (SB2's behaviour), and a learning rate of 1e-4. The rule — the most cans per training
# episode over the last 10,000 steps, adopted only if it beats the paper's scale by more than
# 0.2 cans and collides no more often — was written while those twelve runs were under way,
# after the first had finished; it chose × 0.01, now `reward_scale` in the config. Those runs
# are not part of this notebook; the `learner` sweep (section 6) trains both agents at scale 1
# on this notebook's seeds, beside the config's 0.01, under the full test protocol.

# %% [markdown]
# ## 3. Table 3 analogue: five test runs of 100 episodes per agent
#
# Greedy policies (no exploration), the paper's protocol: every agent runs five independent
# tests of `eval_episodes` episodes; each test counts the cans reached. Evaluation seeds are
# disjoint from training seeds. Every episode is kept (`table3_per_episode`): the CIs of
# section 7 resample the seeds, then the episodes within each seed.

# %%
test_episodes = evaluate.evaluate_runs(config, specs)
save_table(test_episodes, out, evaluate.PER_EPISODE_TABLE)
per_run = evaluate.per_test_run(test_episodes)
save_table(per_run, out, evaluate.PER_RUN_TABLE)
per_seed = analysis.table3(per_run)
save_table(per_seed, out, sweeps.PER_SEED_TABLE)
display(per_seed.round({"mean": 1, "std": 2, "collision_rate": 3}))
run = evaluate.RunData(episodes, config.to_dict(), evaluate.test_units(test_episodes))
measured = {**analysis.test_measurements(run), **analysis.training_measurements(run)}
Markdown(analysis.table3_sentence(measured))

# %% [markdown]
# What the collisions hit. Issue #18's bar asks DDQN for fewer than 0.2 collisions per test
# episode, so where its collisions come from matters: the two moving cylinders (0.1 m/s, to
# and fro along fixed lines across the arena, as fast as the scripted obstacles of ROBOTIS
# stage 4, which step about 1 cm per 0.1 s), the four static obstacles, or the wall. The env
# names the nearest of them at the colliding step (`info["hit"]`).

# %%
by_hit = collisions.collisions_by_hit(test_episodes)
save_table(by_hit, out, "collisions_by_hit")
display(by_hit.round(3))
Markdown(collisions.hit_sentence(by_hit))

# %% [markdown]
# Aggregated over seeds, beside the paper's numbers (which come from one agent of each kind
# and 100-episode tests; at another `eval_episodes` the counts scale with it), and the
# difference DDQN − DQN in cans per 100 test episodes, as a two-level bootstrap:

# %%
summary = analysis.table3_summary(per_seed)
save_table(summary, out, "table3")
display(summary.round({"ours (IQM over seeds)": 2}))
gain = analysis.estimates_table(measured, ["goals_diff_ddqn_minus_dqn", "goals_gain_ddqn_over_dqn"])
save_table(gain, out, "ddqn_minus_dqn")
display(gain.round({"value": 4, "ci_low": 4, "ci_high": 4}))
diff = measured["goals_diff_ddqn_minus_dqn"].estimate
Markdown(
    "No test episodes at this budget." if diff is None else
    f"DDQN − DQN: {diff.value:+.1f} cans per 100 test episodes, 95 % CI [{diff.low:+.1f}, "
    f"{diff.high:+.1f}] ({diff.n}); the paper: "
    f"{analysis.PAPER_TABLE3['ddqn'][0] - analysis.PAPER_TABLE3['dqn'][0]:+.0f}."
)  # fmt: skip

# %% [markdown]
# ## 4. Fig. 10 analogue: one search, from exploring to arrival

# %%
first_ddqn = next(s for s in specs if s.variant == "ddqn")
trace = evaluate.search_trace(first_ddqn.run_dir / MODEL_FILE, "ddqn", seed=77, reading=adopted)
save_table(trace, out, "fig10_search_trace")
fig = figures.plot_search(trace, search.search_layout(), config.control_dt, agent="ddqn")
save_figure(fig, out, "fig10_search")
plt.show()
Markdown(figures.search_caption(trace, config.control_dt, agent="ddqn"))

# %% [markdown]
# The same search as a 3-D replay (meshcat, one static HTML file beside the figures): the
# arena with its static and moving obstacles in step with the robot, the can's position as the
# goal disc.

# %%
poses = trace[["x", "y", "yaw"]].to_numpy()
poses = np.column_stack([poses[:, :2], np.full(len(poses), 0.096), poses[:, 2]])  # base z
can = trace[["target_x", "target_y"]].iloc[0].to_numpy()
replay = flat_episode(
    search.search_layout(),
    poses,
    config.control_dt,
    [can],
    size=(0.21, 0.21, 0.192),
    goal_radius=search.GOAL_RADIUS,
)
page = replay.save(
    out,
    "replay_search",
    title="dqn_object_search: one search",
    caption=f"DDQN seed {first_ddqn.seed}: {len(trace) - 1} steps of {config.control_dt:g} s "
    f"from exploring to {trace['event'].iloc[-1]}. Drag to orbit; the robot replays its poses.",
)
Markdown(
    f"3-D replay: [{page.name}]({page.name}) ({page.stat().st_size / 1e6:.1f} MB, "
    f"{replay.commands} meshcat commands, {replay.frames} frames at {replay.rate} per s)."
)


# %% [markdown]
# ## 5. The two detectors: does the geometric stand-in see what the camera sees?
#
# `detector_views` random poses 0.6–4 m from the can, facing it within ±60°. The pixel
# detector renders the 320 × 240 RGB-D frame (TinyRenderer), segments red pixels and
# back-projects their centroid with eqs. 14–16; the geometric one uses the scene's geometry.

# %%
views = evaluate.detector_agreement(config.detector_views, seed=3)
save_table(views, out, "detector_views")
agreement = evaluate.agreement_summary(views)
save_table(agreement, out, "detector_agreement")
fig = figures.plot_agreement(views)
save_figure(fig, out, "detector_agreement")
plt.show()
display(agreement.round({"value": 4}))
Markdown(figures.agreement_caption(agreement))

# %% [markdown]
# ## 6. Sweeps: the discount factor (Figs. 14/17) and the readings
#
# The sweep is a separate job — every point is this notebook run at one γ and one seed —
# defined in `notebooks/dqn_object_search.sweeps.yaml` and run with
# `roughnav sweep dqn_object_search --name gamma` (or `make sweep PAPER=dqn_object_search
# NAME=gamma`). Here we read its merged table if it has been run at this profile. A sweep point
# keeps one number per seed (no episodes), so the γ claims of section 7 rest on per-seed
# values only.

# %%
merged, left_out = sweeps.current_points(
    sweep_merge.load_merged("dqn_object_search", profile, "gamma", hint=True, config=config),
    sweep_folder("dqn_object_search", profile, "gamma"), "gamma", config.to_dict(),
)  # fmt: skip
if left_out:
    display(Markdown(left_out))
gamma_seeds = None
if merged is not None:
    fig = figures.plot_gamma_sweep(merged)
    save_figure(fig, out, "fig14_17_gamma_sweep")
    plt.show()
    gamma_table = analysis.gamma_table(merged)
    save_table(gamma_table, out, "gamma_sweep")
    display(gamma_table.round({c: 1 for c in gamma_table.columns if "return" in c or "goals" in c}))
    gamma_seeds = analysis.gamma_per_seed(merged)
    save_table(gamma_seeds, out, "gamma_sweep_per_seed")
    display(gamma_seeds.round({"late_reward": 1, "test_goals": 1}))  # γ itself unrounded
    display(Markdown(analysis.gamma_sentence(gamma_seeds)))
measured.update(analysis.gamma_measurements(merged))

# %% [markdown]
# ### One field at a time: the reward scale and the other readings
#
# Each sweep changes one field and keeps the others at this config's values: `learner` the
# reward scale (section 2), `readings` the step limit, `readings_spawn` where cans appear,
# `readings_reward` the reward constants (`roughnav sweep dqn_object_search --name learner`,
# and likewise). The oracle above says what each reading allows; these say what the agents
# learn under it, and how often they collide (collisions per test episode, from each point's
# per-seed Table 3). None of them chose a setting: the reading was chosen by the oracle and
# the paper's sentence, the reward scale on validation seeds (section 2), the reward
# constants and SB2's dueling head on validation seeds too (the sentences after the tables).

# %%
for sweep_name, field in sweeps.FIELD_SWEEPS.items():
    reading_merged, left_out = sweeps.current_points(
        sweep_merge.load_merged("dqn_object_search", profile, sweep_name, hint=True, config=config),
        sweep_folder("dqn_object_search", profile, sweep_name), field, config.to_dict(),
    )  # fmt: skip
    if left_out:
        display(Markdown(left_out))
    if reading_merged is None:
        continue
    folder = sweep_folder("dqn_object_search", profile, sweep_name)
    reading_table = sweeps.sweep_table(
        reading_merged, field, sweeps.point_collisions(folder, field)
    )
    save_table(reading_table, out, f"{sweep_name}_sweep")
    shown = {c: 1 for c in reading_table.columns if "goals" in c or "return" in c}
    display(reading_table.round({**shown, **{c: 3 for c in reading_table if "collision" in c}}))
    display(Markdown(sweeps.field_sweep_sentence(reading_table, field, getattr(config, field))))
display(Markdown(sweeps.reward_validation_sentence()))
display(Markdown(sweeps.dueling_validation_sentence()))

# %% [markdown]
# ## 7. The paper against ours
#
# Every claim of `papers/dqn_object_search.yaml`, judged by the rule it carried before the run
# (`roughnav.verdicts`): the metric, the comparison and an absolute tolerance with its reason.
# Where the paper profile's saved run exists (`results/dqn_object_search/paper`), its
# measurements get their own rows: the paper's own training budget.

# %%
claims = verdicts.claims(facts)
runs = [("", measured, deviations)]
evidence = {
    "": analysis.Evidence(analysis.claims_per_seed(run), config.to_dict(), gamma_seeds, by_hit)
}
saved = RESULTS_DIR / "dqn_object_search" / "paper"
paper_run = None if profile == "paper" else evaluate.load_saved_run(saved)
stale = [] if paper_run is None else sweeps.setup_mismatch(paper_run.parameters)
if stale:
    display(Markdown(
        f"The paper profile's saved run (`{saved.relative_to(RESULTS_DIR.parent)}`) was made with "
        f"another setup (it lacks or differs in {', '.join(f'`{n}`' for n in stale)}): its rows "
        "are left out until it is run again (`roughnav reproduce --profile paper --papers "
        "dqn_object_search`)."
    ))  # fmt: skip
    paper_run = None
if paper_run is not None:
    params = paper_run.parameters
    label = (f"the paper's training budget of {params['total_steps']:,} steps × "
             f"{len(params['seeds'])} seeds, from the paper profile")  # fmt: skip
    runs.append((label, {**analysis.test_measurements(paper_run),
                         **analysis.training_measurements(paper_run)},
                 analysis.profile_deviations(params)))  # fmt: skip
    evidence[label] = analysis.Evidence(analysis.claims_per_seed(paper_run), params)
rows = analysis.judge_claims(claims, runs)
table = verdicts.verdict_table(rows)
verdicts.save(table, out, "reported_vs_ours")
verdicts.show(table)
counts = table["verdict"].value_counts()
Markdown(
    f"{len(claims)} claims, {len(table)} rows: "
    + ", ".join(f"{n} {v}" for v, n in counts.items())
    + ("" if paper_run is None else f"; {len(table) - len(claims)} rows for {label}")
    + "."
)

# %% [markdown]
# The per-seed values every estimate above is made of (goals and collisions per test episode,
# the reward and |TD error| of the training episodes in the spans the rules name):

# %%
for name, ev in evidence.items():
    if name:
        display(Markdown(f"*{name}:*"))
    save_table(ev.per_seed, out, "claims_per_seed" if not name else "claims_per_seed_paper_budget")
    numbers = [c for c in ev.per_seed.columns if c not in ("agent", "seed")]
    display(ev.per_seed.round({c: 1 if "reward" in c or "goals" in c else 3 for c in numbers}))
dqn_goals = interval_estimate(per_seed.loc[per_seed["variant"] == "dqn", "mean"].to_numpy())
ddqn_goals = interval_estimate(per_seed.loc[per_seed["variant"] == "ddqn", "mean"].to_numpy())
collision = {
    a: interval_estimate(per_seed.loc[per_seed["variant"] == a, "collision_rate"].to_numpy())
    for a in AGENTS
}
goal_means = per_seed.groupby("variant")["mean"].mean()
_ = write_metrics(
    out,
    {
        "goals_dqn": dqn_goals.value,
        "goals_ddqn": ddqn_goals.value,
        "ddqn_minus_dqn": goal_means["ddqn"] - goal_means["dqn"],
        "collision_rate_dqn": collision["dqn"].value,
        "collision_rate_ddqn": collision["ddqn"].value,
    },
    headline="goals_ddqn",
    ci=(ddqn_goals.low, ddqn_goals.high),
    sweep_metrics=analysis.sweep_rows(per_seed, binned),
)

# %%
Markdown(verdicts.found_section(analysis.found_paragraphs(rows, evidence), table))

# %% [markdown]
# ## Going further
#
# Open questions, each a change of a few lines and a run at the quick profile.
#
# 1. Turn the shaping off (`SearchReward` with the heading term multiplied by zero): can the
#    agents still learn from +500 / +100 / −100 alone in this budget?
# 2. Replace R_d = 2^(D_c/D_g) by the paper's case description, 2^(D_g/D_c) clipped at 8:
#    does the agent approach the can faster?
# 3. Train with the pixel detector (`train.make_env(0.0, detector="pixel")`): what does it cost
#    per step, and does the policy change?

# %% [markdown]
# ## Exercises that check themselves
#
# Each exercise ends in a cell that checks your answer against the package's own code (the
# env's reward, the learner's target, the robot's kinematics) and says what to look at when it
# is not right yet. Replace the `None` and run the cell; it never stops the notebook. An
# instructor runs the notebook with `solutions=True` (papermill `-p solutions True`) to see
# every check pass with the answers of `roughnav/papers/dqn_object_search/solutions.py`.
#
# **Exercise 1 (swap DQN for Double DQN).** Write the Double DQN target for a batch:
# `ddqn_target(rewards, dones, q_online_next, q_target_next, gamma)`, with `rewards` and
# `dones` of shape (B,) and the two networks' Q-values at the next states of shape (B, A).
# The check compares it with the package's `DoubleDQN` on a random batch.


# %%
def ddqn_target(rewards, dones, q_online_next, q_target_next, gamma):
    """TODO"""
    return None  # your code: shape (B,)


exercises.check("dqn_object_search", "double_dqn_target", ddqn_target, solutions=solutions,
                out_dir=out)  # fmt: skip

# %% [markdown]
# **Exercise 2 (the discount and the horizon).** The +500 of the first detection is paid on the
# 20th step from now, nothing before it (the first step's reward counts undiscounted). What is
# it worth now with the paper's γ = 0.99, and with γ = 0.9? Give `(worth at 0.99, worth at 0.9)`.

# %%
answer_2 = None  # a pair of numbers
exercises.check("dqn_object_search", "discounted_detection", answer_2, solutions=solutions,
                out_dir=out)  # fmt: skip

# %% [markdown]
# **Exercise 3 (move the goal threshold).** The search of section 4 ends when the robot comes
# within 0.2 m of the can. At which step `t` of `trace` would it have ended with a 0.4 m
# threshold? (`trace` has the pose `x`, `y` and the can's `target_x`, `target_y` at every
# step; -1 if it never comes that close.)

# %%
answer_3 = None  # an integer step
exercises.check("dqn_object_search", "goal_radius", answer_3, solutions=solutions, out_dir=out,
                trace=trace)  # fmt: skip
