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
# # Self-supervised, goal-conditioned off-road driving
#
# *Manderson, Gamboa Higuera, Wapnick, Tremblay, Shkurti, Meger, Dudek, "Self-Supervised,
# Goal-Conditioned Policies for Navigation in Unstructured Environments", IROS 2020 — its
# ground-vehicle part.*
#
# **The claim.** A 1:5 off-road buggy needs no hand labels to learn where to drive: its IMU
# measures how rough the ground under it is, and those measurements label what its camera
# saw. A model trained on them predicts, for any sequence of steering actions, the terrain
# classes the next H steps will meet; a random-shooting planner (K-shooting MPC) then keeps
# the buggy on smooth ground — 80 % of its steps against 33 % for random driving, with
# collisions down from 2.45 % to 0.18 % (Table I). Relabelling the planner's own drives with
# goals taken from their future (hindsight) turns the same model into a goal-conditioned
# policy that reaches successive waypoints while keeping its taste for smooth ground
# (Figs. 5–6). The paper's underwater experiments have no simulator here and are not tested.
#
# *Where this notebook writes.* Run here (`make lab`), it writes to
# `results/hindsight_goal_conditioned/lab/`, a scratch folder git ignores; `roughnav reproduce`
# runs it headlessly into `results/hindsight_goal_conditioned/<profile>/` with a run record.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"k": 128, "fit_steps": 3000}
out_dir = "../results/hindsight_goal_conditioned/lab"  # where figures, tables and models go
calibration_steps = None  # steps of the label-calibration drive; None: 40 at smoke, else 900
solutions = False  # True: the instructor's answers fill in every exercise

# %% [markdown]
# ## The setup, as the paper states it

# %%
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from roughnav import exercises, registry, sweep_merge, verdicts
from roughnav.envs.offroad import THRESHOLDS, WINDOW
from roughnav.experiment import AGENTS_DIR, run_all
from roughnav.models.terrain import TerrainModel
from roughnav.papers.hindsight_goal_conditioned import analysis, evaluate, figures, train
from roughnav.papers.hindsight_goal_conditioned.config import VALIDATION_SEED, WAYPOINT_SEED
from roughnav.papers.hindsight_goal_conditioned.data import make_env
from roughnav.papers.hindsight_goal_conditioned.policies import planner
from roughnav.plotting import save_figure, use_style
from roughnav.replay import Replay
from roughnav.results import save_table, write_metrics

use_style()
pd.set_option("display.max_colwidth", None, "display.max_columns", None, "display.width", None)
out = Path(out_dir)
paper = registry.get("hindsight_goal_conditioned")
facts = paper.facts()
config = registry.resolve("hindsight_goal_conditioned", profile, seeds, overrides)
paper_config = registry.resolve("hindsight_goal_conditioned", "paper")
paper.setup_table()

# %% [markdown]
# Our configuration for this profile — every field with its source:

# %%
config.table()

# %% [markdown]
# ### Deviations from the paper
#
# 1. **Simulator, vehicle, ground.** PyBullet, not the paper's (undescribed) simulator: a
#    1:5 buggy with Ackermann steering and rear-wheel drive (`roughnav.sim.robots.CarLike`,
#    0.52 m wheelbase, 10 kg) at a fixed throttle of about 1 m/s, steered by the planner, on
#    a 20 × 20 m heightfield of gentle hills under patches of four classes — smooth, medium,
#    rough (bumps of RMS 0, 1 and 3 cm) and obstacles raised 0.4 m — in the area shares of the
#    paper's Table I "random" row (our proxy for its world, which the paper does not describe).
# 2. **Camera.** A 64 × 36 grey image ray-marched over the heightfield: each pixel shows the
#    albedo of the class it hits, a fixed texture and Lambert shading. The class is visible as
#    brightness, as a real camera sees grass and rock; the model is never told it.
# 3. **Labels.** The IMU is read at 60 Hz inside each control period of 1/3 s (one window of
#    20 samples); the window's RMS linear acceleration is thresholded into smooth / medium /
#    rough, and a bump of the short-range sensor is a collision. We take the vertical axis
#    about its window mean (the lateral and longitudinal ones are shaken by steering and
#    throttle, not by the ground). The paper gives no thresholds: ours are the middles between
#    the classes' median RMS on validation terrains (section 1). The buggy's driven wheels get
#    20 N m each, not `CarLike`'s default 8, with which it stalls in rough patches. Even so it
#    sometimes wedges itself in a rough patch and never gets out, and a buggy that does not
#    move feels nothing: its IMU reads about zero, which the thresholds call smooth. So a
#    **stall** — ending a step less than 10 cm from where the buggy was 2 s before — is
#    labelled an obstacle and ends the episode, as a bump does, and Table I's collision column
#    counts bumps and stalls (`roughnav.envs.offroad.STALL_M` records what we measured before
#    the rule: stalled steps counted smooth, in the data and in the planner's own drives).
# 4. **Waypoints.** Successive distances drawn from N(5.6 m, 2.6 m) — the paper's 28 ± 13 m
#    divided by 5, so 8 waypoints fit on a 20 m terrain; a waypoint counts when the buggy is
#    within 1 m of it (the paper: "a short distance").
# 5. **Goal model.** The paper's goal-conditioned model predicts the distance between a
#    candidate action sequence and the recorded one. Ours predicts the recorded sequence
#    itself from the state and the goal (a head on the LSTM's initial state) and measures a
#    candidate's distance from that prediction, the absolute steering difference per step:
#    the same ranking of candidates, learned from a direct target. It keeps the class head,
#    trained on the recorded actions, so its planner scores a sequence by expected class
#    minus `goal_weight` × distance. Far waypoints are seen at the 3 m clipping length of the
#    goal input, their direction kept. It is fitted on the stage-1 planner's drives *and* the
#    random ones (both recorded with poses, `goal_data="both"`): on the planner's drives,
#    whose actions follow much from the images, a goal tells less. The `goal_data` sweep
#    compares the paper's planner-only data (section 7).
# 6. **Random actions.** The paper does not say how its random actions are drawn. Ours —
#    for the random driving, the random row of Table I and the planner's K candidates — keep
#    the previous steering with probability 0.75 and else draw a new one uniformly (held
#    about 1.3 s on average): independent uniform steering every 1/3 s jitters in place, so
#    that neither the data nor the candidates hold a turn.
# 7. **Budget.** `quick` halves the horizon (8 steps), uses K = 64 sequences and a 64-unit
#    LSTM, and fits on a few thousand steps of driving; `paper` uses H = 16, a 128-unit LSTM
#    and 8,000 gradient steps per fit (Sec. IV), K = 256 (unstated in the paper).
#
# The deviations every measurement of this profile carries (each verdict of section 8 names
# them):

# %%
used = analysis.deviations(config, paper_config)
print("\n".join(f"{k}. {d}" for k, d in enumerate(used, 1)))

# %% [markdown]
# ## 1. The self-supervised labels
#
# Random steering on validation terrains (seed 800,000 on, never used for a reported number):
# every step's RMS acceleration by the class the generator put under the buggy, the
# thresholds those distributions give, and how the measured labels agree with the
# generator's classes. The notebook's labels are noisy by nature: one 1/3 s window on
# patchy ground mixes what the wheels crossed.

# %%
steps = calibration_steps or (40 if profile == "smoke" else 900)
calibration = evaluate.calibration_drive(
    steps, VALIDATION_SEED, config.image_width, config.image_height, config.physics_hz
)
measured_thresholds = analysis.thresholds_from(calibration)
agreement = analysis.label_agreement(calibration)
conf = analysis.confusion(calibration)
save_table(conf, out, "label_confusion")
display(conf)
print(
    f"Thresholds from this drive ({len(calibration)} steps): "
    f"{measured_thresholds[0]:.2f} and {measured_thresholds[1]:.2f} m/s²; the env uses "
    f"{THRESHOLDS[0]:.2f} and {THRESHOLDS[1]:.2f} (fixed once from such a drive). "
    f"The measured label is the generator's class on {agreement:.0%} of the steps off obstacles."
)

# %%
env = make_env(config.image_width, config.image_height, config.physics_hz)
shown = evaluate.drive(
    env,
    evaluate.RandomSteering(VALIDATION_SEED),
    VALIDATION_SEED,
    40 if profile == "smoke" else 300,
)
fig = figures.plot_labels(
    shown["class_map"],
    env.terrain.heightfield.extent,
    shown["path"],
    shown["labels"],
    calibration,
    THRESHOLDS,
)
save_figure(fig, out, "labels")
plt.show()

# %% [markdown]
# ## 2. The stages
#
# Per seed, as runs with named artifacts (a finished stage is loaded, not run again):
# **collect** random driving → **fit** the terrain model → **plan**: drive with K-shooting MPC
# over it, recording poses → **relabel** those drives with hindsight goals and **fit** the
# goal-conditioned model (and, for the ablation, the same with end-of-trajectory goals) →
# **test**: Table I drives and waypoint runs on fresh terrains.

# %%
specs = train.run_specs(config, out / AGENTS_DIR)
every = [(name, spec) for name, group in specs.items() for spec in group]
records = run_all([spec for _, spec in every])
cost = pd.DataFrame(
    [
        {"stage": name, "seed": r["seed"], "wall_s": r["wall_seconds"], **r["summary"]}
        for (name, _), r in zip(every, records, strict=True)
    ]
)
save_table(cost, out, "stage_cost")
display(cost)
print(
    f"{len(cost)} runs, {cost['wall_s'].sum() / 60:.1f} min of work in all (as recorded when "
    "each ran; runs of different seeds run side by side)."
)

# %% [markdown]
# ## 3. Prediction accuracy against horizon
#
# The terrain model's most likely class at each step of the horizon, on held-out random
# drives (a fifth of each seed's episodes, every one on its own terrain), against the floor
# of always guessing the most common class. The paper's 78 % → 60 % is on its real data.

# %%
accuracy = analysis.load_csv(specs["terrain"], train.ACCURACY)
acc = analysis.accuracy_table(accuracy)
save_table(acc, out, "accuracy_by_horizon")
display(acc)
fig = figures.plot_accuracy(acc, facts["reported"]["accuracy"])
save_figure(fig, out, "accuracy_by_horizon")
plt.show()
logs = pd.concat(
    [
        analysis.load_csv(specs[s], train.FIT_LOG).assign(stage=s)
        for s in ("terrain", *train.RELABELS)
    ]
)
fig = figures.plot_fits(logs)
save_figure(fig, out, "fit_loss")
plt.show()

# %% [markdown]
# ## 4. Table I analogue: terrain traversed on-policy and random
#
# Each seed's stage-1 planner and random steering on the same fresh test terrains, each drive
# `test_steps` long (where an episode ends — a bump, a stall, the terrain's edge — the drive
# goes on from a new terrain); the share of its steps in each measured class, the mean of
# per-seed means with a two-level bootstrap CI (seeds, then drives).

# %%
drives = analysis.load_csv(specs["test"], train.DRIVES)
t1 = analysis.table1(drives, facts["reported"])
save_table(t1, out, "table1")
display(t1)
fig = figures.plot_table1(t1)
save_figure(fig, out, "table1")
plt.show()
print(analysis.episode_ends_sentence(analysis.episode_ends(drives)))
plan_ms = drives.loc[drives["policy"] == "on_policy", "plan_ms"].mean()
print(
    f"Planning: {plan_ms:.1f} ms per step to score K = {config.k} sequences of "
    f"H = {config.horizon} in one forward pass (one torch thread, this machine's CPU), "
    f"against a control period of {1e3 * WINDOW / 60:.0f} ms."
)

# %%
paths0 = dict(np.load(specs["test"][0].artifact(train.PATHS)))
fig = figures.plot_drives(paths0, env.terrain.heightfield.extent)
save_figure(fig, out, "fig4_drives")
plt.show()

# %% [markdown]
# ## 5. Fig. 5 analogue: what the goal-conditioned planner weighs
#
# One planning step of the first seed's goal-conditioned model at the start of a waypoint
# run: the K candidate steering sequences, drawn where a kinematic bicycle would take them,
# coloured by their score (expected class and predicted distance to what reached such goals).
# Below, how well each goal model ranks the recorded sequence first among it and 15 random
# ones on held-out stage-1 drives (chance 1/16).

# %%
goal_model = TerrainModel.load(specs["hindsight"][0].artifact(train.MODEL))
mpc = planner(goal_model, config.k, config.goal_weight, specs["test"][0].seed)
obs, _ = env.reset(seed=WAYPOINT_SEED)
chain = evaluate.waypoint_chain(env, WAYPOINT_SEED, config.waypoints)
state = env.robot.state()
env.goal = chain[0]
obs["goal"] = env.goal_vector(state)
mpc.act(obs)
fig = figures.plot_candidates(
    env.terrain.class_map,
    env.terrain.heightfield.extent,
    (state.x, state.y, state.yaw),
    mpc.last_sequences,
    mpc.last_scores,
    tuple(chain[0]),
    WINDOW / 60,
    "Fig. 5 analogue: scored candidate sequences toward a waypoint",
)
save_figure(fig, out, "fig5_candidates")
plt.show()
ranking = pd.concat(
    [analysis.load_csv(specs[s], train.ACCURACY).assign(model=s) for s in train.RELABELS]
)
save_table(ranking, out, "goal_ranking")
display(ranking)

# %% [markdown]
# ## 6. Fig. 6 analogue: successive waypoints
#
# Each controller on the same runs — fresh terrains, 8 waypoints drawn in a chain from the
# start — against a controller that steers straight at the waypoint and ignores the terrain.
# A waypoint not reached within three times the steps its straight-line distance needs is
# skipped; a collision or a stall ends the run.

# %%
runs = analysis.load_csv(specs["test"], train.WAYPOINT_RUNS)
wp = analysis.waypoint_table(runs)
save_table(wp, out, "waypoints")
display(wp)
fig = figures.plot_waypoints(
    paths0, env.terrain.heightfield.extent, runs[runs["seed"] == specs["test"][0].seed]
)
save_figure(fig, out, "fig6_waypoints")
plt.show()

# %% [markdown]
# A 3-D replay of the first seed's goal-conditioned planner on the first waypoint run: the
# terrain, the waypoints and the buggy's poses (a static page that opens in any browser).

# %%
run0 = evaluate.waypoint_run(env, mpc, WAYPOINT_SEED, config.waypoints)
replay = Replay()
replay.terrain(env.terrain.heightfield.heights, env.terrain.heightfield.extent, stride=2)
for k, (x, y) in enumerate(run0["waypoints"]):
    replay.goal((x, y), float(env.terrain.heightfield.height_at(x, y)), 1.0, name=f"waypoint{k}")
replay.path(run0["poses"][:, :3])
replay.vehicle(run0["poses"], WINDOW / 60, size=(0.72, 0.3, 0.15))  # the buggy's chassis
page = replay.save(
    out,
    "replay_waypoints",
    title="hindsight_goal_conditioned: a waypoint run",
    caption=f"Goal-conditioned planner (hindsight), seed {specs['test'][0].seed}: "
    f"{run0['row']['reached']} of {config.waypoints} waypoints reached in "
    f"{run0['row']['steps']} steps. Drag to orbit.",
)
print(f"3-D replay: {page.name} ({page.stat().st_size / 1e6:.1f} MB).")
env.close()

# %% [markdown]
# ## 7. The ablation: hindsight goals against end-of-trajectory goals
#
# The `final_goal` model is the goal-conditioned model fitted on the same drives with one
# goal per trajectory, its end — the original goal, however far — instead of goals drawn from
# each sample's own near future. Its row in section 6's table and its ranking in section 5
# are the evidence; the claim `hindsight_beats_final_goal` below judges the difference.
#
# The `goal_data` sweep (`roughnav sweep hindsight_goal_conditioned --name goal_data`) fits
# the goal models on the planner's drives only, as Sec. III-D has it, against this profile's
# random and planner drives; read here when it has run at this profile (per point, the mean
# over seeds of each seed's share of waypoints reached, and of its on-policy smooth share).

# %%
merged = sweep_merge.load_merged(
    "hindsight_goal_conditioned", profile, "goal_data", hint=True, config=config
)
if merged is not None:
    goal_data = merged.pivot_table(
        index="goal_data", columns="metric", values="value"
    ).reset_index()
    save_table(goal_data, out, "goal_data_sweep")
    display(goal_data)

# %% [markdown]
# ## 8. The paper against ours
#
# Every claim of `papers/hindsight_goal_conditioned.yaml`, judged by the rule it carried
# before the run (`roughnav.verdicts`).

# %%
claims = verdicts.claims(facts)
measured = analysis.claim_estimates(drives, runs, accuracy)
rows = verdicts.assess_all(claims, measured, used)
table = verdicts.verdict_table(rows)
verdicts.save(table, out, "reported_vs_ours")
verdicts.show(table)
tally = table["verdict"].value_counts()
print(f"{len(table)} rows: " + ", ".join(f"{n} {v}" for v, n in tally.items()) + ".")

# %%
headline = measured["smooth_on_policy"]
write_metrics(
    out,
    {
        **{
            name: measured[name].value
            for name in (
                "smooth_on_policy",
                "random_smooth",
                "collision_on_policy",
                "waypoints_reached",
                "accuracy_h1",
                "plan_time_s",
            )
        },
        "final_goal_waypoints": float(
            wp.set_index("controller").loc["final_goal", "reached (share)"]
        ),
        "goal_only_waypoints": float(
            wp.set_index("controller").loc["goal_only", "reached (share)"]
        ),
        "label_agreement": agreement,
    },
    headline="smooth_on_policy",
    ci=(headline.low, headline.high),
    sweep_metrics=analysis.sweep_rows(drives, runs),
)
causes = analysis.likely_causes(rows, t1, agreement, drives)
found = [
    verdicts.found_paragraph(
        r, cause=causes.get(r.claim.id), see=analysis.SEEN[r.claim.id.split("_")[0]] or None
    )
    for r in rows
]
Markdown(verdicts.found_section(found, table))

# %% [markdown]
# ## Going further
#
# 1. Plan with more sequences (`overrides={"k": 256}`): does the on-policy smooth share of
#    section 4 rise, and what does it cost per step?
# 2. Label by the RMS over all three axes instead of the vertical one (edit
#    `rms_acceleration` in `roughnav/sim/offroad.py`): what happens to section 1's agreement?
# 3. Raise `goal_weight`: where does the waypoint reach rate of section 6 stop rising, and
#    what happens to the smooth share along the runs?
#
# ## Exercises that check themselves
#
# Each exercise ends in a cell that checks your answer against the package's own code. Replace
# the `None` and run the cell; it never stops the notebook. An instructor runs the notebook
# with `solutions=True` to see every check pass with the answers of
# `roughnav/papers/hindsight_goal_conditioned/solutions.py`.
#
# **Exercise 1 (a roughness score by hand).** A window of 20 accelerometer samples reads
# (0, 0, 9.81 + 1.5) m/s² and (0, 0, 9.81 − 1.5) m/s² in turn. What RMS linear acceleration
# does the labeller compute, and which class is it with the env's thresholds?

# %%
answer_1 = None  # (rms in m/s², "smooth" | "medium" | "rough")
exercises.check(
    "hindsight_goal_conditioned", "window_rms", answer_1, solutions=solutions, out_dir=out
)

# %% [markdown]
# **Exercise 2 (hindsight goals).** A recording holds two episodes: steps 0–4 and 5–7.
# With a bound of 2 steps, which steps can the hindsight sampler pick as the goal of a sample
# at step 3? And of a sample at step 4?

# %%
answer_2 = None  # (list of steps for 3, list of steps for 4)
exercises.check(
    "hindsight_goal_conditioned", "hindsight_goals", answer_2, solutions=solutions, out_dir=out
)

# %% [markdown]
# **Exercise 3 (the planner's score).** Over a horizon of two steps a model predicts the
# class probabilities (smooth, medium, rough, obstacle) (0.7, 0.2, 0.1, 0) and then
# (0.4, 0.4, 0.1, 0.1). What score does the stage-1 planner give this sequence?

# %%
answer_3 = None  # a number
exercises.check(
    "hindsight_goal_conditioned", "planner_score", answer_3, solutions=solutions, out_dir=out
)
