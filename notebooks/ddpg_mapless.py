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
# # Mapless navigation with DDPG, a curriculum, and an RRT* baseline
#
# *Lyuheng Yuan, "Mapless Navigation Using Deep-RL Algorithms"* (course project, UPenn ESE 650;
# code: lyuheng/650project), after *Tai, Paolo & Liu, "Virtual-to-real deep reinforcement
# learning: continuous control of mobile robots for mapless navigation", IROS 2017*.
#
# **The claim.** A DDPG policy that sees only ten sparse range findings, the target in polar
# coordinates and its own previous velocity learns to drive a TurtleBot to targets in a
# 4 × 4 m arena. Pretrained with no obstacles and fine-tuned with four corner cubes, it reaches
# 100 % of targets in an unseen arena of mixed obstacle shapes, still gets there (slower) in a
# denser one, reacts earlier to a moving cube than to a static one, and drives longer, loopier
# paths than an RRT* planner that knows the map.
#
# *Where this notebook writes.* Run here (`make lab`), it writes to `results/ddpg_mapless/lab/`,
# a scratch folder git ignores, and never over the committed results; `roughnav reproduce` runs
# it headlessly into `results/ddpg_mapless/<profile>/` with a run record.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # training seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"gamma": 0.95}
out_dir = "../results/ddpg_mapless/lab"  # where figures, tables, agents and metrics go
solutions = False  # True: the instructor's answers fill in every exercise

# %% [markdown]
# ## 1. The setup, as the paper states it

# %%
from pathlib import Path

import imageio.v3 as iio
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from roughnav import exercises, registry, sweep_merge, verdicts
from roughnav.evaluation import interval_estimate
from roughnav.experiment import MODEL_FILE, load_episodes, run_all
from roughnav.papers.ddpg_mapless import analysis, evaluate, figures, train
from roughnav.papers.ddpg_mapless.config import TEST_FLOOR_VARIANT
from roughnav.plotting import mean_band, save_figure, use_style
from roughnav.replay import flat_episode
from roughnav.results import out_path, save_table, write_metrics

use_style()
out = Path(out_dir)
paper = registry.get("ddpg_mapless")
facts = paper.facts()
config = registry.resolve("ddpg_mapless", profile, seeds, overrides)
analysis.show_table(paper.setup_table())

# %% [markdown]
# Our configuration for this profile — every field with its source (`paper` profile values
# are the paper's and the authors' code's):

# %%
analysis.show_table(config.table())

# %% [markdown]
# ### Deviations from the paper
#
# 1. **Simulator.** PyBullet with a kinematic TurtleBot-sized disc (radius 0.105 m) instead of
#    Gazebo/ROS: the policy's commands are integrated exactly on the unicycle model at 10 Hz.
#    The paper's point is the learning problem, not wheel dynamics.
# 2. **Collision test.** The paper ends an episode when the minimum range falls below
#    c_o = 0.2 m; we evaluate that on the exact distance from the robot's centre to the
#    nearest obstacle (a dense 360° scan), not on the ten sparse beams, so nothing slips
#    between beams. The ten beams are still the whole observation.
# 3. **Actor output.** SB3's actor ends in tanh for both outputs; the env maps the first one
#    affinely onto v ∈ [0, 0.5] m/s (or [floor, 0.5] m/s, deviation 8), which is a sigmoid of
#    twice the pre-activation — the paper's sigmoid. The critic concatenates state and
#    action at its input (SB3), where Tai et al. merge the action at the second layer.
# 4. **Network size.** `paper` uses Tai et al.'s three 512-unit layers (the authors' code used
#    400-300 with batch norm); `quick` uses 64-64 and `smoke` 32-32 to fit the CPU budget:
#    on a CPU the gradient steps, not the simulator, bound the training speed.
# 5. **Budgets and learner settings.** The paper gives no step counts, seeds or trial counts.
#    `paper` trains 100k + 100k steps on 5 seeds with the authors' code's learner settings
#    (Adam 1e-4, τ = 0.001, exploration std 1 decayed after the first third, a gradient step
#    on 64 transitions every env step). `quick` trains 20k + 140k steps on 2 seeds and,
#    because a shorter run with the authors' settings learns too little to evaluate, uses
#    SB3's defaults Adam 1e-3 and τ = 0.005 with exploration std 0.5, and takes a gradient
#    step on 256 transitions every 4th env step (`train_freq`, `batch_size`): as many sampled
#    transitions per env step as the authors' code, a quarter of the updates, so the CPU
#    can afford more env steps. At every profile Adam runs as PyTorch's fused kernel: the
#    same algorithm, faster on a CPU, though not bit for bit the default implementation.
#    The reward, observation and action are the same.
# 6. **Worlds.** The paper shows its unseen worlds only in pictures: ours are drawn once from
#    fixed seeds (5 mixed obstacles in unseen 1; 8 with narrower gaps in unseen 2). The
#    authors' code samples targets in ±3.6 m (an 8 × 8 m world); we follow the text's 4 × 4 m.
# 7. **Episodes.** 250 steps, as in the authors' training loop; a reached target respawns
#    without ending the episode. Evaluation counts targets: each has 250 steps to be reached,
#    within 0.5 m — the authors' code's testing radius (0.2 m while training).
# 8. **Speed floor** (`speed_floor`, `quick`: always). The authors' test loop never lets the
#    linear command fall below 0.05 m/s (`test_min_speed`); their training loop has no floor.
#    `quick` gives the robot that floor in training and in every evaluation, so the agent is
#    trained on the robot it is tested on, and tested as the authors tested. The reason:
#    earlier quick agents trained without the floor timed out standing in front of obstacles,
#    and collided when floored only at test time. Section 7 and the `deviations` sweep
#    measure both at this profile.
# 9. **Stage (b)'s world** (`stage_b_world`, `quick`: b_random). The paper fine-tunes among
#    four cubes at the corners. `quick` fine-tunes among five obstacles of the unseen
#    worlds' shapes and sizes (as many as unseen env 1 has) placed at random at least 0.4 m
#    apart, redrawn every episode: corner cubes never put an obstacle between the robot and a
#    target in the middle of the arena. The unseen worlds stay unseen as layouts — each is
#    one fixed layout drawn from its own seed — but no longer as a kind of world: unseen
#    env 1 could have been one of the training draws. This makes section 3 a test of
#    generalising to new layouts, a weaker claim than the paper's. World (b) is still
#    evaluated in section 3.
#
# Deviations 8 and 9 change how `quick` trains, and deviation 8 also the robot it is
# evaluated on (the authors' test-mode robot); the evaluation worlds, reward, observation
# and action are the paper's at every profile. What each contributes is measured by the
# sweep `deviations` (section 7), whose point with the paper's own training gets its own
# rows in the verdicts of section 9. The deviations this run uses, computed from its
# config and passed to every verdict:

# %%
used_deviations = analysis.run_deviations(config)
display(
    Markdown(
        "\n".join(f"- {d}" for d in used_deviations)
        or "- none of deviations 8 and 9: this run trains as the paper does"
    )
)

# %% [markdown]
# ## 2. Train: the curriculum (a → b) and, as an ablation, (b) from scratch
#
# Each seed trains in its own process; a finished run is loaded, not retrained. Stage (b)
# trains in the world `stage_b_world` names:

# %%
print(
    f"stage (b) world: {config.stage_b_world}; robot speed floor in training and "
    f"evaluation: {config.robot_min_speed:.2f} m/s"
)
specs = train.run_specs(config, out / "agents")
seed_list = ", ".join(map(str, config.seeds))  # for the sentences below
records = run_all(specs)
analysis.show_table(
    pd.DataFrame(
        [
            {
                "variant": r["variant"],
                "seed": r["seed"],
                "wall_s": r["wall_seconds"],
                **r["summary"],
            }
            for r in records
        ]
    ),
    precision=1,
)

# %% [markdown]
# ### Fig. 3 analogue: training curves of stage (a) and stage (b)

# %%
window = max(config.steps_stage_a // 10, 100)
curves = analysis.training_curves(load_episodes(specs), window=window)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
for variant, label in (("curriculum", "curriculum a → b"), ("scratch", "(b) from scratch")):
    part = curves[curves["variant"] == variant]
    mean_band(axes[0], part, "timestep", "return", label=label)
    mean_band(axes[1], part, "timestep", "success_rate", label=label)
for ax in axes:
    ax.axvline(config.steps_stage_a, color="0.5", ls="--", lw=1, label="stage (b) starts")
    ax.set_xlabel("training step (env steps)")
axes[0].set(ylabel="episode return (reward units)", title="Fig. 3 analogue: return")
axes[1].set(ylabel="targets reached / attempted", title="Fig. 3 analogue: success rate")
axes[0].legend(fontsize=8)
axes[1].legend(fontsize=8)
save_figure(fig, out, "fig3_training_curves")
plt.show()
last = curves[curves["timestep"] == curves.groupby("variant")["timestep"].transform("max")]
final = last.groupby("variant")["success_rate"].mean()
display(
    Markdown(
        f"In the last {window}-step bin of training the curriculum agents reach "
        f"{final.get('curriculum', np.nan):.0%} of the targets they attempt and the agents "
        f"trained on stage (b)'s world from scratch {final.get('scratch', np.nan):.0%} (mean "
        f"over seeds {seed_list}; the band spans them)."
    )
)

# %% [markdown]
# ## 3. Evaluation on world (b) and the two unseen worlds
#
# Every agent drives to `eval_targets` fresh targets per world (evaluation seeds disjoint
# from training seeds), on the robot it was trained with (its speed floor). A target ends as
# reached, collision (the robot restarts) or time-out. World (b) is the paper's stage (b),
# four corner cubes, whichever world stage (b) trained in. The table gives the IQM over
# seeds with a bootstrap CI over seeds (rliable); the verdicts of section 9 use CIs over
# seeds and targets.

# %%
driven = evaluate.drive_runs(config, specs)  # the driven targets, kept for sections 7 and 9
per_seed = evaluate.evaluate_runs(config, specs, driven=driven)
save_table(per_seed, out, "evaluation_per_seed")
table = analysis.aggregate(per_seed)
table.insert(2, "paper_success", table["world"].map(analysis.paper_success()).astype(object))
save_table(table, out, "evaluation")
analysis.show_table(table)
ev = table.set_index(["variant", "world"])
display(
    Markdown(
        "The curriculum agents reach "
        + ", ".join(
            f"{ev.loc[('curriculum', w), 'success']:.2f} of the targets in world {w} "
            f"({ev.loc[('curriculum', w), 'collision']:.2f} collide, "
            f"{ev.loc[('curriculum', w), 'timeout']:.2f} time out)"
            for w in ("b", "unseen1", "unseen2")
        )
        + f"; a reached target takes {ev.loc[('curriculum', 'unseen1'), 'time_s']:.1f} s in "
        f"unseen env 1 and {ev.loc[('curriculum', 'unseen2'), 'time_s']:.1f} s in unseen env 2 "
        f"(IQM over seeds {seed_list} of {int(ev['targets_per_seed'].max())} targets "
        "each)."
    )
)

# %% [markdown]
# ### Fig. 4 analogue: the worlds and the curriculum agent's trajectories

# %%
best = next(s for s in specs if s.variant == "curriculum")
fig4 = analysis.fig4_runs(config, best.run_dir / MODEL_FILE)
fig = figures.plot_fig4(fig4, f"seed-{best.seed} curriculum agent")
save_figure(fig, out, "fig4_worlds_trajectories")
plt.show()
display(
    Markdown(
        f"Of {len(next(iter(fig4.values()))[1])} targets per world the seed-{best.seed} agent "
        "reaches "
        + ", ".join(
            f"{int((run['outcome'] == 'reached').sum())} in world {w}"
            for w, (_, run) in fig4.items()
        )
        + "; the legend gives each target's outcome."
    )
)

# %% [markdown]
# ## 4. Fig. 5 analogue: DDPG against RRT* on the same numbered targets
#
# RRT* (OMPL) knows the map: it plans from the robot to each target in turn, keeping the
# collision range c_o plus 10 cm from obstacles, and a pure-pursuit controller with the same
# speed limits drives the path on the paper's robot (no speed floor: it may stop to turn on
# the spot), from the DDPG agent's start. Both count a target as reached within the same 0.5 m. The
# table compares detours — each driven length over the straight line from where that robot
# began the target to the edge of the 0.5 m disc — because after a collision DDPG restarts
# elsewhere.

# %%
fig5 = analysis.fig5_sequence(config, best.run_dir / MODEL_FILE)
fig = figures.plot_fig5(fig5)
save_figure(fig, out, "fig5_rrt_vs_ddpg")
plt.show()
fig5_lengths = analysis.fig5_table(fig5, config.eval_arrive_distance)
save_table(fig5_lengths, out, "fig5_path_lengths")
analysis.show_table(fig5_lengths)
both = fig5_lengths.dropna(subset=["ratio_ddpg_over_rrt"])
display(
    Markdown(
        f"DDPG reaches {int((fig5_lengths['ddpg_outcome'] == 'reached').sum())} and RRT* "
        f"{int((fig5_lengths['rrt_outcome'] == 'reached').sum())} of the {len(fig5_lengths)} "
        f"targets; over the {len(both)} both reach, DDPG's detour is "
        f"{both['ddpg_detour'].mean():.2f} and RRT*'s {both['rrt_detour'].mean():.2f} on "
        f"average (1.00 is the straight line), a mean ratio of "
        f"{both['ratio_ddpg_over_rrt'].mean():.2f}."
        if len(both)
        else "No target is reached by both planners: there is no ratio to compare."
    )
)

# %% [markdown]
# ### A 3-D replay of the target sequence
#
# The same DDPG drive through the numbered targets of unseen env 1, as a meshcat scene you can
# orbit (one static HTML file beside the figures; no server needed). The robot is the
# TurtleBot3 Burger's footprint as a box; the targets fade from first to last.

# %%
legs = fig5["ddpg"].attrs["poses"]  # per target: world time, x, y, z, yaw at every step
poses = np.concatenate([legs[0]] + [leg[1:] for leg in legs[1:]])[:, 1:]
dt = float(np.median(np.diff(legs[0][:, 0])))  # the control period
replay = flat_episode(
    fig5["layout"],
    poses,
    dt,
    fig5["targets"],
    size=(0.21, 0.21, 0.192),
    goal_radius=config.eval_arrive_distance,
)
reached = int((fig5["ddpg"]["outcome"] == "reached").sum())
page = replay.save(
    out,
    "replay_unseen1",
    title="ddpg_mapless: a target sequence in unseen env 1",
    caption=f"DDPG seed {best.seed} (curriculum) through {len(fig5['targets'])} numbered targets "
    f"in unseen env 1: {reached} reached, {len(poses) - 1} steps of {dt:g} s. Drag to "
    "orbit; the robot replays its poses.",
)
Markdown(
    f"3-D replay: [{page.name}]({page.name}) ({page.stat().st_size / 1e6:.1f} MB, "
    f"{replay.commands} meshcat commands, {replay.frames} frames at {replay.rate} per s)."
)


# %% [markdown]
# ## 5. Fig. 6 analogue: reacting to the same cube, static and moving
#
# Does the agent react earlier to a moving cube? A fair test keeps everything else equal:
# in each probe the same agent starts at the same pose with the same goal, and the cube
# starts at the same place on the straight line between them — absent, standing still, or
# crossing the line at 0.2 m/s (alternately to the robot's left and right). Eight start
# poses (one approach direction in each eighth of the circle, the cube placed in the central
# 0.8 × 0.8 m, drawn from a fixed seed) and every trained curriculum agent: evaluation only,
# deterministic. A reaction is the first step a command departs from the obstacle-free run's
# by more than 0.1 (normalised); a run that never departs is censored at the end of the
# compared steps. Per probe: ω's reaction to each cube, the lead (static minus moving), the
# time the linear command stays below the obstacle-free run's, and how each run ends.

# %%
traces = evaluate.fig6_probes(config, specs)
reactions = evaluate.probe_reactions(traces)
traces.to_csv(out_path(out, "fig6_traces.csv"), index=False)
save_table(reactions, out, "fig6_probes")
fig = figures.plot_fig6(traces, reactions, seed=best.seed, pose=0)
save_figure(fig, out, "fig6_static_vs_moving")
plt.show()
analysis.show_table(reactions, precision=1)
n_probes = len(reactions)
display(
    Markdown(
        f"Over {n_probes} probes (seeds {', '.join(map(str, sorted(set(reactions['seed']))))} × "
        f"{reactions['pose'].nunique()} start poses) ω departs from the obstacle-free run's "
        f"after {reactions['reaction_static_s'].mean():.2f} s with the static cube and "
        f"{reactions['reaction_moving_s'].mean():.2f} s with the moving one (mean lead "
        f"{reactions['omega_lead_s'].mean():+.2f} s; the moving cube is reacted to earlier in "
        f"{int((reactions['omega_lead_s'] > 0).sum())} probes, later in "
        f"{int((reactions['omega_lead_s'] < 0).sum())}). The agent slows down for "
        f"{reactions['slow_static_s'].mean():.1f} s facing the static cube and "
        f"{reactions['slow_moving_s'].mean():.1f} s facing the moving one. "
        f"{int(reactions['collision_moving'].sum())} of {n_probes} moving-cube runs and "
        f"{int((reactions['outcome_static'] == 'collision').sum())} static-cube runs end in a "
        f"collision; {int((reactions['outcome_static'] == 'reached').sum())} static and "
        f"{int((reactions['outcome_moving'] == 'reached').sum())} moving runs reach the goal."
    )
)

# %% [markdown]
# ## 6. Ablation: is the curriculum needed?
#
# The same total steps spent on stage (b)'s world from scratch, evaluated like the
# curriculum agents.

# %%
ablation = table[table["world"] == "unseen1"][["variant", "success", "success_ci", "collision",
                                               "time_s", "path_m", "seeds"]]  # fmt: skip
save_table(ablation, out, "ablation_curriculum_vs_scratch")
analysis.show_table(ablation)
abl = ablation.set_index("variant")
display(
    Markdown(
        f"In unseen env 1 the curriculum agents reach {abl.loc['curriculum', 'success']:.2f} "
        f"{abl.loc['curriculum', 'success_ci']} of the targets and the agents trained from "
        f"scratch {abl.loc['scratch', 'success']:.2f} {abl.loc['scratch', 'success_ci']} "
        "(IQM over seeds, CI over seeds)."
    )
)

# %% [markdown]
# ## 7. Staying put, the speed floor, and what each deviation contributes
#
# For each curriculum agent, the table counts its time-outs in unseen env 1 (the
# evaluation's targets), how many of them end with the robot staying put (its last 100
# positions all within 25 cm of where it ends: standing, turning on the spot, or circling as
# tightly as a floored robot can), and asks the critic at each time-out's last state: is the
# actor's command worth more than driving on at full speed with the same turn? Staying put
# forever is worth nothing; a critic that prefers it has learned that stopping for one step
# and then driving on — what exploration noise always did in training — costs almost
# nothing.

# %%
cur_specs = [s for s in specs if s.variant == "curriculum"]
stalls = analysis.stall_analysis(config, cur_specs, driven=driven)
save_table(stalls, out, "stalls_unseen1")
analysis.show_table(stalls)
display(
    Markdown(
        f"{int(stalls['timeouts'].sum())} of the curriculum agents' "
        f"{int(stalls['targets'].sum())} targets in unseen env 1 time out, and "
        f"{int(stalls['staying_put'].sum())} of those time-outs end with the robot staying put."
    )
)

# %% [markdown]
# The authors' own test loop never lets the linear command fall below 0.05 m/s
# (`test_min_speed`, from their code). Agents trained without a floor are evaluated that way
# too, beside the plain evaluation of section 3; agents trained with it already drive so.

# %%
floor_seed = None
if config.speed_floor == "test":
    floor_seed = evaluate.evaluate_runs(config, cur_specs, min_speed=config.test_min_speed)
    floor_seed["variant"] = TEST_FLOOR_VARIANT
    floor_table = analysis.aggregate(
        pd.concat([per_seed[per_seed["variant"] == "curriculum"], floor_seed])
    )
    save_table(floor_table, out, "evaluation_test_floor")
    analysis.show_table(floor_table[["variant", "world", "success", "success_ci", "collision",
                                     "collision_ci", "timeout", "timeout_ci"]])  # fmt: skip
    ft = floor_table.set_index(["variant", "world"])
    display(
        Markdown(
            f"In unseen env 1 the authors' test mode takes success from "
            f"{ft.loc[('curriculum', 'unseen1'), 'success']:.2f} to "
            f"{ft.loc[(TEST_FLOOR_VARIANT, 'unseen1'), 'success']:.2f} and collisions from "
            f"{ft.loc[('curriculum', 'unseen1'), 'collision']:.2f} to "
            f"{ft.loc[(TEST_FLOOR_VARIANT, 'unseen1'), 'collision']:.2f}."
        )
    )
else:
    print(
        f"trained and evaluated with the floor ({config.robot_min_speed:.2f} m/s): the test "
        "mode is the plain evaluation of section 3"
    )

# %% [markdown]
# ### Deviations 8 and 9: the `deviations` sweep
#
# The sweep `deviations` (in `notebooks/ddpg_mapless.sweeps.yaml`; run with
# `roughnav sweep ddpg_mapless --name deviations`) runs this whole notebook with the speed
# floor at test time only or always, and stage (b) in the paper's corner cubes or in random
# layouts — four points, everything else at this profile. Where the floor is at test time
# only, the curriculum agents are reported twice: evaluated plain (no floor) and in the
# authors' test mode. Here we read its merged table if it has been run at this profile; its
# point `speed_floor=test, stage_b_world=b` is the paper's own training, judged in section 9.

# %%
merged_dev = sweep_merge.load_merged(
    "ddpg_mapless", profile, "deviations", hint=True, config=config
)
deviations = None
if merged_dev is not None:
    saved = sweep_merge.sweep_folder("ddpg_mapless", profile, "deviations") / "aggregated.csv"
    deviations = analysis.deviations_table(
        merged_dev, pd.read_csv(saved) if saved.exists() else None
    )
    fig = figures.plot_deviations(deviations, analysis.paper_success())
    save_figure(fig, out, "deviations_sweep")
    plt.show()
    save_table(deviations, out, "deviations_sweep")
    analysis.show_table(deviations)
    dv = deviations[(deviations["variant"] == "curriculum") & (deviations["world"] == "unseen1")]
    display(
        Markdown(
            "Success of the curriculum agents in unseen env 1 (IQM over seeds): "
            + "; ".join(
                f"floor {r['speed_floor']}, stage (b) {r['stage_b_world']}: {r['success']:.2f} "
                f"[{r['success_low']:.2f}, {r['success_high']:.2f}]"
                for r in dv.to_dict("records")
            )
            + "."
        )
    )

# %% [markdown]
# ### Training length: the `budget` sweep
#
# How does success grow with training? The sweep `budget` (in
# `notebooks/ddpg_mapless.sweeps.yaml`; run with `roughnav sweep ddpg_mapless --name budget`)
# runs this whole notebook at each stage-(b) length of its grid. Here we read its merged table
# if it has been run at this profile.

# %%
merged = sweep_merge.load_merged("ddpg_mapless", profile, "budget", hint=True, config=config)
budget = None
if merged is not None:
    saved = sweep_merge.sweep_folder("ddpg_mapless", profile, "budget") / "aggregated.csv"
    budget = analysis.budget_table(merged, pd.read_csv(saved) if saved.exists() else None)
    fig = figures.plot_budget_sweep(budget, analysis.paper_success())
    save_figure(fig, out, "budget_sweep")
    plt.show()
    save_table(budget, out, "budget_sweep")
    analysis.show_table(budget)
    bu = budget[(budget["variant"] == "curriculum") & (budget["world"] == "unseen1")]
    bu = bu.sort_values("steps_stage_b")
    display(
        Markdown(
            "Success of the curriculum agents in unseen env 1 (IQM over seeds) against "
            "stage-(b) steps: "
            + "; ".join(f"{r['steps_stage_b']}: {r['success']:.2f}" for r in bu.to_dict("records"))
            + "."
        )
    )

# %% [markdown]
# ## 8. One episode in unseen world 1

# %%
frames = evaluate.episode_frames(best.run_dir / MODEL_FILE, "unseen1", seed=3, steps=250)
iio.imwrite(out / "episode_unseen1.gif", np.stack(frames[::2]), duration=200, loop=0)
plt.imshow(frames[-1])
plt.axis("off")
plt.title(f"last of {len(frames)} frames (episode_unseen1.gif)")
plt.show()

# %% [markdown]
# ## 9. The paper against ours
#
# Each claim of `papers/ddpg_mapless.yaml` carries its rule, written before the run: the
# metric, the comparison and an absolute tolerance with its reason (`roughnav.verdicts`).
# Our estimate is the mean over seeds of each seed's mean, with a 95 % two-level bootstrap
# CI (seeds, then targets or start poses within each seed) wherever per-target outcomes
# exist; the method and n stand beside each CI. A claim that passes only with this run's
# deviations reads *reproduced with deviations* and names them; the paper's own training,
# read from the `deviations` sweep (one rate per seed there, so a CI over seeds only), has
# rows of its own.

# %%
claims = verdicts.claims(facts)
targets = evaluate.target_outcomes(driven)
measured = analysis.measure_claims(targets, fig5_lengths, best.seed, reactions)
paper_setup = analysis.paper_setup_measurements(merged_dev, profile)
rows = analysis.verdict_rows(claims, measured, used_deviations, paper_setup)
reported = verdicts.verdict_table(rows)
verdicts.save(reported, out, "reported_vs_ours")
verdicts.show(reported)
counts = reported["verdict"].value_counts()
display(
    Markdown(
        f"Of {len(reported)} rows ({len(claims)} claims, and the paper's own training for "
        f"the success rates): "
        + ", ".join(f"{counts[v]} {v}" for v in verdicts.VOCABULARY if v in counts)
        + "."
    )
)

# %% [markdown]
# The per-seed values each verdict rests on (for the Fig. 5 ratio, the one seed whose
# sequence was driven; for the paper's own training, the sweep's seeds):

# %%
claims_per_seed = analysis.per_seed_table(claims, measured, paper_setup)
save_table(claims_per_seed, out, "reported_vs_ours_per_seed")
analysis.show_table(claims_per_seed)

# %%
headline = measured["success_unseen1"].estimate
metrics = write_metrics(
    out,
    {
        **{m: (v.estimate.value if v.estimate else float("nan")) for m, v in measured.items()},
        "timeouts_staying_put_unseen1": float(
            stalls["staying_put"].sum() / max(stalls["timeouts"].sum(), 1)
        ),
        "success_unseen1_test_floor": interval_estimate(
            floor_seed[floor_seed["world"] == "unseen1"]["success"].to_numpy()
        ).value
        if floor_seed is not None
        else float("nan"),
    },
    headline="success_unseen1",
    ci=(headline.low, headline.high) if headline else None,
    sweep_metrics=analysis.sweep_rows(
        per_seed if floor_seed is None else pd.concat([per_seed, floor_seed])
    ),
)

# %%
paragraphs = analysis.found_paragraphs(
    rows,
    analysis.likely_causes(targets, fig5_lengths, reactions),
    analysis.paper_setup_causes(merged_dev),
)
display(Markdown(verdicts.found_section(paragraphs, reported)))

# %% [markdown]
# ## Going further
#
# Open questions, each a change of a few lines and a run at the quick profile.
#
# 1. Set `overrides={"steps_stage_a": 5000}` (a short pretraining): how do the curriculum
#    and training on stage (b)'s world from scratch compare now?
# 2. Set `overrides={"speed_floor": "test", "stage_b_world": "b"}`: the paper's training at
#    this profile's budget. Where do its targets end: reached, collision or time-out?
# 3. Swap the reward for `roughnav.envs.rewards.ProgressReward` with a time cost: do the
#    circles of Fig. 5 shrink?
# 4. Give the policy 20 beams instead of 10 (`roughnav.envs.mapless.MaplessNavEnv` builds its
#    lidar in ten lines). Does unseen env 2 get easier?

# %% [markdown]
# ## Exercises that check themselves
#
# Each exercise ends in a cell that checks your answer against the package's own code (the
# env's reward, the learner's target, the robot's kinematics) and says what to look at when it
# is not right yet. Replace the `None` and run the cell; it never stops the notebook. An
# instructor runs the notebook with `solutions=True` (papermill `-p solutions True`) to see
# every check pass with the answers of `roughnav/papers/ddpg_mapless/solutions.py`.
#
# **Exercise 1 (the reward by hand).** A step takes the robot from 1.20 m to 1.17 m from its
# target, without arriving or colliding. What reward does the paper's reward (Sec. III-C) pay?

# %%
answer_1 = None  # a number
exercises.check("ddpg_mapless", "progress_reward", answer_1, solutions=solutions, out_dir=out)

# %% [markdown]
# **Exercise 2 (move the goal threshold).** Fig. 5's sequence counts a target reached when the
# robot's centre comes within 0.5 m of it. How many of its targets would count with 0.7 m?
# The run kept every target's driven points, `fig5["ddpg"].attrs["trajectories"]` (a list of
# (x, y) per target, in the table's order), and the table has each target's `goal_x`, `goal_y`
# and `outcome`.

# %%
answer_2 = None  # an integer
exercises.check("ddpg_mapless", "arrive_threshold", answer_2, solutions=solutions, out_dir=out,
                table=fig5["ddpg"])  # fmt: skip

# %% [markdown]
# **Exercise 3 (add lidar noise).** Real range finders are noisy. Write
# `add_range_noise(obs, sigma, rng)`: the 14-value observation with Gaussian noise of standard
# deviation `sigma` (in the observation's units, m / 3.5 m) added to its 10 ranges only,
# clipped to [0, 1]; `rng` is a `numpy.random.Generator`.


# %%
def add_range_noise(obs, sigma, rng):
    """TODO"""
    return None  # your code


exercises.check("ddpg_mapless", "lidar_noise", add_range_noise, solutions=solutions, out_dir=out)
