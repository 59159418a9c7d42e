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
# # A3C navigation over unknown rough terrain
#
# *Zhang, Niroui, Ficocelli, Nejat, "Robot Navigation of Environments with Unknown Rough
# Terrain Using Deep Reinforcement Learning", IEEE SSRR 2018 — the paper this workbook is
# named after.*
#
# **The claim.** A Jaguar 4x4 sees a depth image, a robot-centred elevation map and its
# orientation (roll, pitch and the heading to its goal); an LSTM actor-critic trained by
# asynchronous advantage actor-critic (A3C) in nine parallel workers picks one of four
# primitives — forward, backward, turn left, turn right — and learns to reach goals over hills,
# valleys and rubble it has never seen. Trained on 100 m² terrains with 70–90 % traversable
# area, it reaches 71–85 % of its goals on new terrains of 100 m² and 400 m² (Table I), more
# where more of the terrain is traversable; its failures come from sliding into valleys it
# cannot climb out of.
#
# *Where this notebook writes.* Run here (`make lab`), it writes to
# `results/a3c_rough_terrain/lab/`, a scratch folder git ignores, and never over the committed
# results; `roughnav reproduce` runs it headlessly into `results/a3c_rough_terrain/<profile>/`
# with a run record.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # training seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"workers": 4, "total_steps": 300000}
out_dir = "../results/a3c_rough_terrain/lab"  # where figures, tables, agents and metrics go
throughput_steps = None  # steps per throughput run (1, 2 workers); None: min(3000, total_steps)
solutions = False  # True: the instructor's answers fill in every exercise

# %% [markdown]
# ## 1. The setup, as the paper states it

# %%
import os
import platform
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import torch
from IPython.display import Markdown, display

from roughnav import exercises, registry, sweep_merge, verdicts
from roughnav.experiment import AGENTS_DIR, load_episodes, run_all
from roughnav.papers.a3c_rough_terrain import (
    analysis,
    behaviour,
    evaluate,
    figures,
    train,
    validation,
)
from roughnav.papers.a3c_rough_terrain.config import CONTROL_PERIOD, POLICIES, condition_name
from roughnav.paths import sweep_folder
from roughnav.plotting import save_figure, use_style
from roughnav.replay import Replay
from roughnav.results import save_table, write_metrics
from roughnav.sim.terrain import TerrainSpec, generate_with_traversability, traversability_map

use_style()
pd.set_option(
    "display.max_colwidth",
    None,
    "display.max_rows",
    None,
    "display.max_columns",
    None,
    "display.width",
    None,
)
out = Path(out_dir)
paper = registry.get("a3c_rough_terrain")
facts = paper.facts()
config = registry.resolve("a3c_rough_terrain", profile, seeds, overrides)
paper_config = registry.resolve("a3c_rough_terrain", "paper")
paper.setup_table()

# %% [markdown]
# Our configuration for this profile — every field with its source:

# %%
config.table()

# %% [markdown]
# ### Deviations from the paper
#
# 1. **Simulator and vehicle.** PyBullet instead of ROS/Gazebo: the terrain is a heightfield
#    (0.1 m cells) generated to a target traversable fraction — hills, valleys, rubble piles —
#    where a cell is traversable below a 25° slope and a 0.15 m step; the vehicle is a
#    Jaguar-sized 4x4 skid-steer under PyBullet contact (`roughnav.sim.robots.Jaguar4x4`), which
#    climbs, slides and flips. The primitives are 0.6 m/s forward or backward and 0.8 rad/s
#    turns, each held for 0.2 s (the paper states none of the three).
# 2. **Elevation map.** Read from the height array around the robot (4 × 4 m, heights
#    relative to the ground under it), not built online by OctoMap and grid_map: ours is the
#    map those would converge to, without their noise and holes. The depth image is a compiled
#    ray march over the same heights.
# 3. **Terrains.** A new terrain for every training episode, its traversable fraction drawn
#    from 70–90 %, rather than a fixed pool of 2,000; test terrains come from seeds no
#    training episode uses. Start and goal are 3–8 m apart on traversable cells at least 1 m
#    from the edge, at both sizes (the paper does not give the distances).
# 4. **Terminal states.** Stuck means the wheels turn and the robot does not move: over the
#    last 5 s the commands asked for at least 1 m of travel and the base's path was under a
#    tenth of it (`stuck_rule="slip"`; the paper gives no rule). Flipped means tilting past
#    75°. Our terrains end at the heightfield's edge, where the paper's environments are
#    bounded: leaving the terrain is an undesirable terminal state too (`off_terrain`).
#    A time-out (600 steps) is terminal and costs −0.5 like the others, as eq. 4 says.
#    Terrains have no obstacles, so "repeated collision" cannot happen. (Sessions 10–11 ended
#    an episode as stuck when the base moved less than 5 cm in 5 s, whatever it was asked to
#    do; on validation terrains that ended 10 of 12 random episodes that were only turning
#    or dithering, and every flip of a random or a straight-ahead policy was a fall off the
#    terrain's edge.)
# 5. **Budget.** `quick` trains 2 workers (this machine has 2 cores) on 32 px depth images
#    and 48-cell maps (the smallest the elevation branch's kernels accept) with a 128-unit
#    LSTM, for a small fraction of the paper's ~22,000 episodes, at 60 Hz physics;
#    `paper` trains 9 workers at 84 × 84 with a 256-unit LSTM at 240 Hz for 4.6M steps.
#    The convolution layers keep the paper's filters and kernels at every profile.
#    In a budget of 1 % of the paper's, `quick` also learns faster and trains less of the
#    network: RMSprop at 7e-4 with an update every 20 steps (the paper's 1e-4 and 60 make
#    60k steps into 1,000 small updates), and the depth and elevation branches left at their
#    seeded random initialisation (`train_conv`): the LSTM and heads learn on fixed random
#    terrain features. Pilots on validation terrains (outside the run records, so evidence
#    for the choice and not results) trained the whole network at 7e-4 and 20 and reached
#    no goal greedily; with the branches fixed, the same learner reached some. The `learner`
#    sweep below shows the two on the notebook's own seeds.
# 6. **How the network reads the orientation.** At `quick` the network reads
#    the goal bearing as its sine and cosine, not as the angle, and the encoded orientation
#    also enters the LSTM directly beside the conv features, besides Fig. 2's orientation
#    layer added to the elevation features (`bearing_encoding`, `orientation_skip`). Read as
#    an angle, a goal just behind on the left (+0.999 π) and one just behind on the right
#    (−0.999 π) are the two most different inputs although they need the same turn; a probe
#    of session 19's agents (in the validation folder's README, evidence for the choice and
#    not a result) found them turning away from a goal behind them and dithering across
#    that wrap until the time-out. The change was adopted by a rule on validation seeds
#    (below, after the learner sweep); `paper` keeps the paper's reading.
# 7. **Optimiser.** RMSprop with ε = 1e-5 (unstated in the paper; Mnih et al.'s 0.1 damps
#    every step whose gradient RMS is below 0.1, and eq. 4's rewards are small); gradient
#    norms clipped at 40 (unstated; common A3C practice).
# 8. **Seeds.** The paper reports one training; we train several seeds and judge with a
#    two-level bootstrap over seeds and test episodes.
# 9. **Entropy weight.** `quick` trains with ζ = 0, no entropy term, where the paper has
#    0.01. At 0.01, quick's agents ended their 60k steps with all but uniform action
#    distributions (1.384 nats, uniform being 1.386): eq. 4's rewards are small (0.003 a
#    step on average early in training) and the policy gradient mostly noise, while the
#    entropy term pulls the same way every update. Adopted by a rule on validation seeds
#    (below, after the GAE validation); `paper` keeps 0.01.
#
# The deviations every measurement of this profile carries (each verdict of section 9 names
# them):

# %%
used = analysis.deviations(config, paper_config)
print("\n".join(f"{k}. {d}" for k, d in enumerate(used, 1)))

# %% [markdown]
# ## 2. The terrains (Fig. 4 analogue)
#
# Three 100 m² terrains from the generator, at 90, 85 and 80 % traversable area: height and,
# in red, what the vehicle cannot climb.

# %%
rng = np.random.default_rng(4)
fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
shares = []
for ax, t in zip(axes, (0.9, 0.85, 0.8), strict=True):
    hf = generate_with_traversability(TerrainSpec(10.0, 10.0, 0.1), t, rng, 25.0, 0.15)
    free = traversability_map(hf, 25.0, 0.15)
    shares.append(
        {
            "target": t,
            "traversable": float(free.mean()),
            "height range (m)": float(np.ptp(hf.heights)),
        }
    )
    ax.imshow(hf.heights, origin="lower", extent=hf.extent, cmap="terrain")
    ax.contourf(
        np.ma.masked_where(free, ~free),
        origin="lower",
        extent=hf.extent,
        colors=["red"],
        alpha=0.35,
    )
    ax.set(title=f"{t:.0%} target, {free.mean():.1%} traversable", xlabel="x (m)", ylabel="y (m)")
fig.suptitle("Fig. 4 analogue: generated 100 m² terrains (red: not traversable)")
fig.tight_layout()
save_figure(fig, out, "fig4_terrains")
pd.DataFrame(shares)

# %% [markdown]
# ## 3. Train
#
# One A3C run per seed, each with `workers` processes on one model in shared memory (a
# finished run is loaded, not retrained). Every worker copies the shared weights, acts for
# up to t_max = 60 steps, and applies its gradient (eqs. 1–3) to the shared weights with a
# shared RMSprop.

# %%
specs = train.run_specs(config, out / AGENTS_DIR)
records = run_all(specs)
episodes = load_episodes(specs)
summary = analysis.training_summary(episodes, records, last=min(200, len(episodes)))
save_table(summary, out, "training_cost")
display(summary)
print(
    f"{len(specs)} runs of {config.total_steps:,} env steps with {config.workers} worker(s): "
    f"{summary['wall_s'].sum() / 60:.1f} min of training in all (as recorded when each was "
    f"trained), {summary['steps_per_s'].median():.0f} env steps/s median, "
    f"{summary['episodes'].mean():.0f} episodes per run on average."
)

# %% [markdown]
# ## 4. Figs. 5–6 analogues: reward and steps per episode
#
# The paper averages over 500 episodes; we average over a window of a tenth of the fewest
# episodes a seed ran (at least 10), mean and min–max band over seeds.

# %%
fewest = int(episodes.groupby("seed").size().min()) if len(episodes) else 0
window = max(10, fewest // 10)
curves = analysis.training_curves(episodes, window)
save_table(curves, out, "training_curves")
fig = figures.plot_training_curves(curves, window)
save_figure(fig, out, "fig5_6_training_curves")
first, last = (
    curves[curves["episode"] == curves["episode"].min()],
    curves[curves["episode"] == curves["episode"].max()],
)
print(
    f"Averaged over the last {window} episodes (mean over seeds): cumulative reward "
    f"{first['return'].mean():.2f} at the start, {last['return'].mean():.2f} at the end "
    f"(paper: about 0.5 at convergence); steps per episode {first['steps'].mean():.0f} → "
    f"{last['steps'].mean():.0f} (paper: 208); training success "
    f"{first['success'].mean():.0%} → {last['success'].mean():.0%}."
)

# %% [markdown]
# ## 5. Table I analogue, with the baselines
#
# Every trained seed, greedy (the most likely action), on `eval_episodes` fresh terrains per
# cell — 100 m² and 400 m², 90 / 85 / 80 % traversable — the same terrains, starts and goals
# for every policy; beside them a **straight-to-goal heuristic** (turn toward the goal until
# within 0.2 rad of it, then drive; it sees no terrain) and a **random** policy, so that
# what learning added is visible. Rates with 95 % CIs (two-level bootstrap: seeds, then
# episodes within each seed; the baselines are one "seed").

# %%
test = evaluate.evaluate_episodes(config, specs)
save_table(test, out, "test_episodes")
t1 = analysis.table1(test, facts["reported"])
save_table(t1, out, "table1")
display(t1)
rate = (
    test.assign(success=test["outcome"] == "success")
    .groupby(["policy", "condition"])["success"]
    .mean()
)
print(
    "Success on 100 m², 90 %: "
    + ", ".join(f"{p} {rate.get((p, '100_90'), float('nan')):.0%}" for p in POLICIES)
    + "."
)

# %% [markdown]
# ## 6. How episodes end
#
# The share of test episodes ending in each way, per policy and cell: the paper names
# sliding into valleys and getting stuck as its failure.

# %%
shares = analysis.outcome_shares(test)
save_table(shares, out, "outcomes")
fig = figures.plot_outcomes(shares)
save_figure(fig, out, "outcomes")
display(shares)

# %% [markdown]
# Which way each policy turns: a turn in place with the goal more than 0.2 rad off the
# heading is toward the goal or away from it. The straight-to-goal heuristic turns toward it
# by construction; a policy that ignores the bearing turns each way about as often. A policy
# that drives backward to a goal behind it steers its rear at the goal, and those turns count
# as away: the last column, the share of steps driven in reverse, tells the two apart.

# %%
turns = behaviour.turn_table(test)
save_table(turns, out, "turns")
display(turns.round({"share toward": 3, "share of steps in reverse": 3}))
print(behaviour.turn_sentence(turns))

# %% [markdown]
# How decided the trained network is: its action distribution's entropy and the probability
# of its likeliest action, averaged over its test steps. The tables above play it greedily;
# a network near a uniform choice acts on the argmax of nearly equal logits, which tells
# little about what it learned (session 22 found quick's agents trained with the paper's
# entropy weight there: 1.384 nats of 1.386).

# %%
decided = behaviour.decisiveness_table(test)
save_table(decided, out, "decisiveness")
display(decided.round(3))
print(behaviour.decisiveness_sentence(decided))

# %% [markdown]
# The paper takes the likeliest action (Sec. III-B), and so do Table I and the verdicts. A
# policy can be better than its argmax: where the likeliest action alternates between turning
# left and right, the greedy robot spins in place until the time-out, while drawing from the
# same distribution breaks the loop. The same agents on the 100 m², 90 % test terrains, their
# actions drawn:

# %%
sampled = evaluate.sampled_episodes(config, specs)
drawn = behaviour.greedy_vs_sampled(test, sampled)
save_table(drawn, out, "greedy_vs_sampled")
display(drawn.round(3))
print(behaviour.sampled_sentence(drawn))

# %% [markdown]
# ## 7. Action time and training throughput
#
# The paper selects an action in 0.074 s. Ours is the mean wall time of the network's forward
# pass per test step (one torch thread, this machine's CPU). Throughput: env steps per second
# of short A3C runs at 1 and 2 workers (an untrained network; the same code as training),
# and the share of a worker's time in the env, in choosing actions and in learning.

# %%
agent_steps = test[test["policy"] == "a3c"]
print(
    f"Action selection: {agent_steps['action_time_s'].mean() * 1e3:.2f} ms per step on "
    f"{platform.processor() or platform.machine()} with torch {torch.__version__} "
    f"(paper: 74 ms)."
)
scaling = pd.DataFrame(
    train.measure_throughput(
        train.run_params(config), (1, 2), throughput_steps or min(3000, config.total_steps)
    )
).assign(machine=f"this machine ({len(os.sched_getaffinity(0))} cores)")
save_table(scaling, out, "throughput")
display(scaling)
split = analysis.time_split(records)
save_table(split, out, "training_time_split")
display(split)
fig = figures.plot_throughput(scaling)
save_figure(fig, out, "throughput")
one, two = scaling.set_index("workers")["steps_per_s"].reindex([1, 2])
print(
    f"{one:.0f} env steps/s with one worker, {two:.0f} with two ({two / one:.2f}x); per "
    f"worker the learner (batched forward, backward, update) takes "
    f"{split['learner share'].mean():.0%} of the time, acting "
    f"{split['acting share'].mean():.0%} and the env {split['env share'].mean():.0%}."
)

# %% [markdown]
# Workers beyond this machine's cores (printed above) share them; the paper profile's 9
# workers want 9 cores, and how throughput scales past this machine's cores is not measured in
# this notebook.
#
# ## 8. Figs. 7–8 analogues: a path over the terrain, and a 3-D replay
#
# The first seed's first successful test episode on 100 m², 90 % (its first episode if none
# succeeded): the top view over the elevation map with start S and goal E, and the height
# along the path.

# %%
seed0 = test[
    (test["policy"] == "a3c") & (test["seed"] == specs[0].seed) & (test["condition"] == "100_90")
]
ok = seed0[seed0["outcome"] == "success"]
pick = int((ok if len(ok) else seed0)["episode"].iloc[0])
shown = evaluate.record_episode("a3c", specs[0].run_dir / train.POLICY_FILE, 100, 0.9, pick, config)
fig = figures.plot_path(
    shown,
    f"Figs. 7-8 analogue: test episode {pick} on 100 m², 90 % "
    f"({shown['outcome']}, {shown['row']['steps']} steps)",
)
save_figure(fig, out, "fig7_8_path")
replay = Replay()
replay.terrain(shown["heights"], shown["extent"])
replay.goal(shown["goal"], shown["goal_z"])
replay.path(shown["poses"][:, :3])
replay.vehicle(shown["poses"], CONTROL_PERIOD, size=(0.70, 0.53, 0.25))  # the Jaguar's chassis
page = replay.save(
    out,
    "replay_100_90",
    title="a3c_rough_terrain: one test episode",
    caption=f"A3C seed {specs[0].seed}, test episode {pick} on a new 100 m², 90 % "
    f"terrain: {shown['outcome']} after {shown['row']['steps']} steps. "
    "Drag to orbit; the vehicle replays its poses.",
)
print(
    f"3-D replay: {page.name} ({page.stat().st_size / 1e6:.1f} MB, {replay.commands} meshcat "
    f"commands), a static page that opens in any browser."
)

# %% [markdown]
# ### Which part of the network to train: the learner sweep
#
# Deviation 5's `train_conv` on the notebook's own seeds and test terrains —
# `roughnav sweep a3c_rough_terrain --name learner`: the same learner (RMSprop 7e-4, updates
# every 20 steps, 60k steps) training the whole network as the paper does (`true`), or with the
# depth and elevation branches fixed at their random initialisation (`false`, quick's). Each
# point's test success per cell, the mean over its seeds.

# %%
policy_hashes = {s.seed: s.record()["artifacts"][train.POLICY_FILE] for s in specs}
merged = sweep_merge.load_merged("a3c_rough_terrain", profile, "learner", hint=True, config=config)
if merged is not None:
    learner = analysis.sweep_table(merged, "train_conv")
    save_table(learner, out, "learner_sweep")
    display(learner)
    print(analysis.learner_sentence(learner))
    print(analysis.own_point_sentence(sweep_folder("a3c_rough_terrain", profile, "learner"),
                                      learner, "train_conv", config.train_conv, test,
                                      policy_hashes, config=config))  # fmt: skip

# %% [markdown]
# The entropy weight ζ first stayed at the paper's 0.01. Session 18's pilots had it at 0.001
# reaching more goals greedily, on one seed. Validation runs
# (`results/a3c_rough_terrain/validation/entropy`: three validation seeds per weight, judged
# on validation terrains by a rule written before they ran) decided:

# %%
print(analysis.entropy_validation_sentence())

# %% [markdown]
# Deviation 6, the network's reading of the orientation, was judged the same way
# (`results/a3c_rough_terrain/validation/orientation`: the current reading's agents are the
# entropy validation's 0.01-weight agents, the same seeds and terrains):

# %%
print(analysis.orientation_validation_sentence())

# %% [markdown]
# With that reading adopted, generalised advantage estimation in the policy step (λ = 0.95,
# eq. 2's advantage being λ = 1) was judged by the same rule
# (`results/a3c_rough_terrain/validation/gae`):

# %%
print(analysis.gae_validation_sentence())

# %% [markdown]
# With the bearing read as sine and cosine, the entropy weight was judged again, at 0.001 and
# at 0 (`results/a3c_rough_terrain/validation/entropy_low`; its README has the diagnosis
# that prompted it: quick's agents trained at 0.01 ended with all but uniform action
# distributions, the entropy term's steady pull outweighing a policy gradient that is mostly
# noise at eq. 4's small rewards):

# %%
print(validation.entropy_low_sentence())

# %% [markdown]
# ### More training: the budget sweep
#
# How success grows with the training budget is a sweep over `total_steps` —
# `roughnav sweep a3c_rough_terrain --name budget` (`notebooks/a3c_rough_terrain.sweeps.yaml`);
# every point runs this notebook at one budget. Here we read its merged table when it exists
# at this profile (each point's test success per cell, the mean over its seeds).

# %%
merged = sweep_merge.load_merged("a3c_rough_terrain", profile, "budget", hint=True, config=config)
budget = None
if merged is not None:
    budget = analysis.sweep_table(merged, "total_steps")
    save_table(budget, out, "budget_sweep")
    display(budget)
    difference = analysis.budget_difference(sweep_folder("a3c_rough_terrain", profile, "budget"))
    print(analysis.budget_sentence(budget, difference=difference))
    print(analysis.own_point_sentence(sweep_folder("a3c_rough_terrain", profile, "budget"),
                                      budget, "total_steps", config.total_steps, test,
                                      policy_hashes, config=config))  # fmt: skip

# %% [markdown]
# ## 9. The paper against ours
#
# Every claim of `papers/a3c_rough_terrain.yaml`, judged by the rule it carried before the run
# (`roughnav.verdicts`): the metric, the comparison, an absolute tolerance and its reason.

# %%
claims = verdicts.claims(facts)
measured = analysis.claim_estimates(test)
rows = analysis.judge_claims(claims, measured, used)
table = verdicts.verdict_table(rows)
verdicts.save(table, out, "reported_vs_ours")
verdicts.show(table)
tally = table["verdict"].value_counts()
print(f"{len(table)} rows: " + ", ".join(f"{n} {v}" for v, n in tally.items()) + ".")

# %%
headline = measured["success_100_90"]
write_metrics(
    out,
    {
        **{
            f"success_{condition_name(s, t)}": measured[f"success_{condition_name(s, t)}"].value
            for s in (100, 400)
            for t in (0.9, 0.85, 0.8)
        },
        "heuristic_success_100_90": float(rate.get(("heuristic", "100_90"), float("nan"))),
        "random_success_100_90": float(rate.get(("random", "100_90"), float("nan"))),
        "action_time_s": measured["action_time_s"].value,
        "steps_per_s_2_workers": float(two),
    },
    headline="success_100_90",
    ci=(headline.low, headline.high),
    sweep_metrics=analysis.sweep_rows(test),
)
budget_apart = sweep_merge.settings_apart("a3c_rough_terrain", profile, "budget", config)
causes = analysis.likely_causes(rows, summary, shares, test, config, paper_config, budget,
                                budget_apart)  # fmt: skip
found = [
    verdicts.found_paragraph(
        r, cause=causes.get(r.claim.id), see=analysis.SEEN[r.claim.id.split("_")[0]]
    )
    for r in rows
]
Markdown(verdicts.found_section(found, table))

# %% [markdown]
# ## Going further
#
# Open questions, each a change of a few lines and a run at the quick profile.
#
# 1. Train with more workers on a machine with more cores (`overrides={"workers": 8}`): how do
#    the steps per second (section 7) and the training curves of section 4 change?
# 2. Hide the terrain from the network (zero the depth and elevation inputs in
#    `TerrainA3CNet.features`): how close does the agent come to the straight-to-goal row?
# 3. Change the control period (`CONTROL_PERIOD` in the config) to 0.1 s: what happens to the
#    cumulative reward of Fig. 5, and why (eq. 4's μ / Δt)?
# 4. Give the network the paper's reading of the orientation back (`overrides={"bearing_encoding":
#    "angle", "orientation_skip": False}`, deviation 6): how do the turns toward the goal in
#    section 6's turn table change, and how often do episodes end in a time-out?

# %% [markdown]
# ## Exercises that check themselves
#
# Each exercise ends in a cell that checks your answer against the package's own code (the
# env's reward, the learner's target, the robot's kinematics) and says what to look at when it
# is not right yet. Replace the `None` and run the cell; it never stops the notebook. An
# instructor runs the notebook with `solutions=True` (papermill `-p solutions True`) to see
# every check pass with the answers of `roughnav/papers/a3c_rough_terrain/solutions.py`.
#
# **Exercise 1 (eq. 4 by hand).** The closest the robot has been to its goal is 3.00 m; after
# this 0.2 s step it is 2.94 m away, neither at the goal nor failed. What reward does eq. 4
# pay?

# %%
answer_1 = None  # a number
exercises.check("a3c_rough_terrain", "eq4_reward", answer_1, solutions=solutions, out_dir=out)

# %% [markdown]
# **Exercise 2 (the n-step returns of eq. 2).** A worker's segment earns the rewards
# 0.01, 0.02, 0, −0.5, the last a failure that ends the episode. With Γ = 0.99, what return
# R_t does A3C compute for each of the four steps? Give a list, R_0 first.

# %%
answer_2 = None  # a list of four numbers
exercises.check("a3c_rough_terrain", "n_step_returns", answer_2, solutions=solutions,
                out_dir=out)  # fmt: skip

# %% [markdown]
# **Exercise 3 (what counts as traversable).** The terrains are generated to a traversable
# share, judged cell by cell with the env's limits (25° of slope, a 0.15 m step within the
# robot's 0.5 m footprint, on a 0.1 m grid). What is the steepest plain hillside, in degrees,
# on which every cell counts as traversable?

# %%
answer_3 = None  # degrees
exercises.check("a3c_rough_terrain", "steepest_plane", answer_3, solutions=solutions,
                out_dir=out)  # fmt: skip
