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

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # training seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"gamma": 0.95}
out_dir = "../results/ddpg_mapless/quick"  # where figures, tables, agents and metrics go

# %% [markdown]
# ## 1. The setup, as the paper states it

# %%
from pathlib import Path

import imageio.v3 as iio
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import display

from roughnav import registry, sweep_merge
from roughnav.evaluation import claims_table, interval_estimate, paper_vs_ours
from roughnav.experiment import load_episodes, run_all
from roughnav.papers.ddpg_mapless import analysis, evaluate, figures, train
from roughnav.papers.ddpg_mapless.config import EVAL_WORLDS, TEST_FLOOR_VARIANT
from roughnav.plotting import draw_layout, draw_targets, mean_band, save_figure, use_style
from roughnav.results import save_table, write_metrics

use_style()
out = Path(out_dir)
paper = registry.get("ddpg_mapless")
facts = paper.facts()
config = registry.resolve("ddpg_mapless", profile, seeds, overrides)
paper.setup_table()

# %% [markdown]
# Our configuration for this profile — every field with its source (`paper` profile values
# are the paper's and the authors' code's):

# %%
config.table()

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
# sweep `deviations` (section 7).

# %% [markdown]
# ## 2. Train: the curriculum (a → b) and, as an ablation, (b) from scratch
#
# Each seed trains in its own process; a finished run is loaded, not retrained. Stage (b)
# trains in the world `stage_b_world` names:

# %%
print(
    f"stage (b) world: {config.stage_b_world}; robot speed floor in training and "
    f"evaluation: {config.robot_min_speed} m/s"
)
specs = train.run_specs(config, out / "agents")
records = run_all(specs)
pd.DataFrame(
    [
        {"variant": r["variant"], "seed": r["seed"], "wall_s": r["wall_seconds"], **r["summary"]}
        for r in records
    ]
)

# %% [markdown]
# ### Fig. 3 analogue: training curves of stage (a) and stage (b)

# %%
curves = analysis.training_curves(load_episodes(specs), window=max(config.steps_stage_a // 10, 100))
fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
for variant, label in (("curriculum", "curriculum a → b"), ("scratch", "(b) from scratch")):
    part = curves[curves["variant"] == variant]
    mean_band(axes[0], part, "timestep", "return", label=label)
    mean_band(axes[1], part, "timestep", "success_rate", label=label)
for ax in axes:
    ax.axvline(config.steps_stage_a, color="0.5", ls="--", lw=1)
    ax.set_xlabel("training step")
axes[0].set(ylabel="episode return", title="Fig. 3 analogue: return")
axes[1].set(ylabel="targets reached / attempted", title="Fig. 3 analogue: success rate")
axes[1].text(config.steps_stage_a, 0.02, " stage (b) starts", color="0.4", fontsize=8)
axes[0].legend()
save_figure(fig, out, "fig3_training_curves")

# %% [markdown]
# ## 3. Evaluation on world (b) and the two unseen worlds
#
# Every agent drives to `eval_targets` fresh targets per world (evaluation seeds disjoint
# from training seeds), on the robot it was trained with (its speed floor). A target ends as
# reached, collision (the robot restarts) or time-out. World (b) is the paper's stage (b),
# four corner cubes, whichever world stage (b) trained in.

# %%
driven = evaluate.drive_runs(config, specs)  # the driven targets, kept for section 7
per_seed = evaluate.evaluate_runs(config, specs, driven=driven)
save_table(per_seed, out, "evaluation_per_seed")
table = analysis.aggregate(per_seed)
table.insert(2, "paper_success", table["world"].map({"unseen1": 1.0}).astype(object))
save_table(table, out, "evaluation")
table

# %% [markdown]
# ### Fig. 4 analogue: the worlds and the curriculum agent's trajectories

# %%
best = next(s for s in specs if s.variant == "curriculum")
fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
for ax, world in zip(axes, EVAL_WORLDS, strict=True):
    env = evaluate.make_eval_env(world, config.eval_arrive_distance,
                           robot_min_speed=config.robot_min_speed)  # fmt: skip
    run = evaluate.drive_targets(
        evaluate.policy_of(evaluate.load_model(best.run_dir / "model.zip")), env, 5, 7, 250
    )
    draw_layout(ax, env.arena.layout)
    for points, row in zip(run.attrs["trajectories"], run.to_dict("records"), strict=True):
        xy = np.asarray(points)
        ax.plot(xy[:, 0], xy[:, 1], lw=1.2)
        ax.plot(row["goal_x"], row["goal_y"], marker="*", ms=10, color="tab:green")
    ax.set_title(f"world {world}: {', '.join(run['outcome'])}", fontsize=8)
    env.close()
fig.suptitle("Fig. 4 analogue: five targets per world (seed-0 curriculum agent)")
save_figure(fig, out, "fig4_worlds_trajectories")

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
fig5 = analysis.fig5_sequence(config, best.run_dir / "model.zip")
fig, axes = plt.subplots(1, 2, figsize=(10, 4.6))
for ax, name in zip(axes, ("rrt", "ddpg"), strict=True):
    draw_layout(ax, fig5["layout"])
    draw_targets(ax, fig5["targets"])
    paths = (
        [r["trajectory"] for r in fig5["rrt"]]
        if name == "rrt"
        else fig5["ddpg"].attrs["trajectories"]
    )
    for points in paths:
        xy = np.asarray(points)
        ax.plot(xy[:, 0], xy[:, 1], lw=1.3)
axes[0].set_title("Fig. 5a analogue: RRT* + pure pursuit")
axes[1].set_title("Fig. 5b analogue: DDPG agent")
save_figure(fig, out, "fig5_rrt_vs_ddpg")
fig5_lengths = analysis.fig5_table(fig5, config.eval_arrive_distance)
save_table(fig5_lengths, out, "fig5_path_lengths")
fig5_lengths

# %% [markdown]
# ## 5. Fig. 6 analogue: reacting to a static and to a moving cube
#
# The same start, goal and agent in three probes: no obstacle, a static cube ahead, and a
# cube crossing the path at 0.2 m/s. The reaction time is the first moment the agent's
# command departs (by more than 0.1 in normalised units) from what it does with no obstacle.

# %%
probe = analysis.fig6_probe(config, best.run_dir / "model.zip")
reaction = analysis.reaction_times(probe)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), sharex=True)
for name, style in (("none", ":"), ("static", "-"), ("moving", "--")):
    part = probe[probe["probe"] == name]
    axes[0].plot(part["t_s"], part["v"], ls=style, label=name)
    axes[1].plot(part["t_s"], part["omega"], ls=style, label=name)
for name, color in (("static", "tab:orange"), ("moving", "tab:green")):
    for ax in axes:
        if np.isfinite(reaction[name]):
            ax.axvline(reaction[name], color=color, lw=0.8)
axes[0].set(xlabel="time (s)", ylabel="v (m/s)", title="Fig. 6 analogue: linear velocity")
axes[1].set(xlabel="time (s)", ylabel="ω (rad/s)", title="Fig. 6 analogue: angular velocity")
axes[0].legend()
save_figure(fig, out, "fig6_static_vs_moving")
save_table(probe, out, "fig6_probe")
pd.Series(reaction, name="reaction time (s)")

# %% [markdown]
# ## 6. Ablation: is the curriculum needed?
#
# The same total steps spent on stage (b)'s world from scratch, evaluated like the
# curriculum agents.

# %%
ablation = table[table["world"] == "unseen1"][["variant", "success", "success_ci", "collision",
                                               "time_s", "path_m", "seeds"]]  # fmt: skip
save_table(ablation, out, "ablation_curriculum_vs_scratch")
ablation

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
stalls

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
    display(floor_table[["variant", "world", "success", "success_ci", "collision",
                         "collision_ci", "timeout", "timeout_ci"]])  # fmt: skip
else:
    print(
        f"trained and evaluated with the floor ({config.robot_min_speed} m/s): the test "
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
# authors' test mode. Here we read its merged table if it has been run at this profile.

# %%
merged_dev = sweep_merge.load_merged("ddpg_mapless", profile, "deviations", hint=True)
deviations = None
if merged_dev is not None:
    saved = sweep_merge.sweep_folder("ddpg_mapless", profile, "deviations") / "aggregated.csv"
    deviations = analysis.deviations_table(
        merged_dev, pd.read_csv(saved) if saved.exists() else None
    )
    save_figure(
        figures.plot_deviations(deviations, analysis.paper_success()), out, "deviations_sweep"
    )
    save_table(deviations, out, "deviations_sweep")
deviations

# %% [markdown]
# ### Training length: the `budget` sweep
#
# How does success grow with training? The sweep `budget` (in
# `notebooks/ddpg_mapless.sweeps.yaml`; run with `roughnav sweep ddpg_mapless --name budget`)
# runs this whole notebook at each stage-(b) length of its grid. Here we read its merged table
# if it has been run at this profile.

# %%
merged = sweep_merge.load_merged("ddpg_mapless", profile, "budget", hint=True)
budget = None
if merged is not None:
    saved = sweep_merge.sweep_folder("ddpg_mapless", profile, "budget") / "aggregated.csv"
    budget = analysis.budget_table(merged, pd.read_csv(saved) if saved.exists() else None)
    save_figure(figures.plot_budget_sweep(budget, analysis.paper_success()), out, "budget_sweep")
    save_table(budget, out, "budget_sweep")
budget

# %% [markdown]
# ## 8. One episode in unseen world 1

# %%
frames = evaluate.episode_frames(best.run_dir / "model.zip", "unseen1", seed=3, steps=250)
iio.imwrite(out / "episode_unseen1.gif", np.stack(frames[::2]), duration=200, loop=0)
plt.imshow(frames[-1])
plt.axis("off")
plt.title(f"last of {len(frames)} frames (episode_unseen1.gif)")

# %% [markdown]
# ## 9. The paper against ours

# %%
cur = per_seed[per_seed["variant"] == "curriculum"]
success1 = interval_estimate(cur[cur["world"] == "unseen1"]["success"].to_numpy())
success2 = interval_estimate(cur[cur["world"] == "unseen2"]["success"].to_numpy())
time1 = cur[cur["world"] == "unseen1"]["time_s"].mean()
time2 = cur[cur["world"] == "unseen2"]["time_s"].mean()
ratio = fig5_lengths["ratio_ddpg_over_rrt"].dropna()
source = "papers/ddpg_mapless.yaml"
numbers = paper_vs_ours(
    [("success rate, unseen env 1", facts["reported"]["success_unseen1"]["value"], success1)],
    tolerance=0.1,
    source=source,
)
claims = claims_table(
    [
        (
            "unseen env 2: targets reached, more slowly",
            "reached eventually, taking longer",
            f"success {success2}; {time2:.1f} s vs {time1:.1f} s per target",
            success2.value > 0.5 and time2 > time1,
        ),
        (
            "earlier reaction to a moving cube (Fig. 6)",
            "angular velocity changes ahead of the static case",
            f"moving {reaction['moving']:.1f} s vs static {reaction['static']:.1f} s",
            reaction["moving"] < reaction["static"],
        ),
        (
            "longer, loopier paths than RRT* (Fig. 5)",
            "circles and U-turns compared with RRT*",
            f"DDPG / RRT* detour {ratio.mean():.2f} over the {len(ratio)} of "
            f"{config.fig5_targets} targets both reached (the rule needs half)",
            len(ratio) >= config.fig5_targets / 2 and ratio.mean() > 1.0,
        ),
    ],
    source=source,
)
verdicts = pd.concat([numbers, claims], ignore_index=True)
save_table(verdicts, out, "reported_vs_ours")
write_metrics(
    out,
    {
        "success_unseen1": success1.value,
        "success_unseen2": success2.value,
        "reaction_static_s": reaction["static"],
        "reaction_moving_s": reaction["moving"],
        "path_ratio_ddpg_rrt": float(ratio.mean()) if len(ratio) else float("nan"),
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
    ci=(success1.low, success1.high),
    sweep_metrics=analysis.sweep_rows(
        per_seed if floor_seed is None else pd.concat([per_seed, floor_seed])
    ),
)
verdicts

# %% [markdown]
# ## Exercises
#
# 1. Set `overrides={"steps_stage_a": 5000}` (a short pretraining): how do the curriculum
#    and training on stage (b)'s world from scratch compare now?
# 2. Set `overrides={"speed_floor": "test", "stage_b_world": "b"}`: the paper's training at
#    this profile's budget. Where do its targets end: reached, collision or time-out?
# 3. Swap the reward for `roughnav.envs.rewards.ProgressReward` with a time cost: do the
#    circles of Fig. 5 shrink?
# 4. Give the policy 20 beams instead of 10 (`roughnav.envs.mapless.MaplessNavEnv` builds its
#    lidar in ten lines). Does unseen env 2 get easier?
