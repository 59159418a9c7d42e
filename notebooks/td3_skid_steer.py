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
# # TD3 on a skid-steering Husky in environments of three scales
#
# *Júnior, Cerqueira, Conceição, Ribeiro, "TD3-Based Deep Reinforcement Learning for
# Skid-Steering Robot Navigation in Multi-Scale Environments", applying the goal-driven TD3
# method of Cimurs, Suh and Lee (IEEE RA-L 2022).*
#
# **The claim.** A Clearpath Husky — a skid-steer: it turns by letting its wheels slip — sees
# 20 lidar distances, the goal in polar coordinates and its last command, and a TD3 policy
# turns that into (v, ω). Trained in a 20 × 20 m world (B) the critic's Q values and loss
# converge in about 8 h; in a sparse 24 × 28 m world (A) they never settle; in a 14 × 14 m
# world with narrow passages (C) they take 26 h (Table I). The model trained in B reaches its
# goals without collision in all three worlds (Figs. 9–11). The paper argues, without measuring
# it, that slip makes the problem harder than for a differential drive, and reports that the
# robot sometimes pauses near the goal.
#
# *Where this notebook writes.* Run here (`make lab`), it writes to
# `results/td3_skid_steer/lab/`, a scratch folder git ignores, and never over the committed
# results; `roughnav reproduce` runs it headlessly into `results/td3_skid_steer/<profile>/` with
# a run record.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # training seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"train_worlds": ["A", "B", "C"]}
out_dir = "../results/td3_skid_steer/lab"  # where figures, tables, agents and metrics go
solutions = False  # True: the instructor's answers fill in every exercise

# %% [markdown]
# ## 1. The setup, as the paper states it

# %%
from pathlib import Path

import pandas as pd
from IPython.display import Markdown, display

from roughnav import exercises, registry, sweep_merge, verdicts
from roughnav.envs import skid_steer as ss
from roughnav.evaluation import Estimate, interval_estimate
from roughnav.experiment import AGENTS_DIR, MODEL_FILE, load_episodes, run_all
from roughnav.papers.td3_skid_steer import analysis, evaluate, figures, train
from roughnav.papers.td3_skid_steer.config import WORLDS, variant_name
from roughnav.plotting import save_figure, use_style
from roughnav.replay import flat_episode
from roughnav.results import save_table, write_metrics

use_style()
# every table in full: no truncated text, no hidden rows or columns
pd.set_option("display.max_colwidth", None, "display.max_rows", None,
              "display.max_columns", None, "display.width", None)  # fmt: skip
out = Path(out_dir)
paper = registry.get("td3_skid_steer")
facts = paper.facts()
config = registry.resolve("td3_skid_steer", profile, seeds, overrides)
paper_config = registry.resolve("td3_skid_steer", "paper")  # the paper's budgets, to compare
paper.setup_table()

# %% [markdown]
# Our configuration for this profile — every field with its source:

# %%
config.table()

# %% [markdown]
# ### Eq. 11 and the discount factor
#
# Away from the goal and the obstacles every step pays r = 1/d + cos θ + v − |ω|. Standing
# still, facing the goal, at distance d pays 1/d + 1 **per step**, forever; arriving pays
# +100 **once** and ends the episode. A time-out is not terminal (Cimurs' code bootstraps
# through it), so the value of stopping short is (1/d + 1) / (1 − γ). Wherever that exceeds
# 100 the optimal policy is *not* to arrive:

# %%
linger = analysis.eq11_table()
save_table(linger, out, "eq11_lingering_value", floatfmt=".6g")
display(analysis.eq11_display(linger))
stand = linger.set_index("gamma")["value of standing at 0.55 m"]
print(
    f"Standing 0.55 m from the goal out-earns arriving (100) for gamma in "
    f"{', '.join(f'{g:g}' for g in stand.index[stand > 100])}; at Cimurs' "
    f"{analysis.CIMURS_GAMMA:g} it is worth {stand[analysis.CIMURS_GAMMA]:,.0f}, "
    f"{stand[analysis.CIMURS_GAMMA] / 100:,.0f} times arriving. The break-even gamma at the "
    f"goal radius ({ss.GOAL_RADIUS} m) is {ss.break_even_gamma():.4f}; we train with gamma = "
    f"{config.gamma:g}, where standing at 0.55 m is worth "
    f"{ss.lingering_value(config.gamma, 0.55):.1f} against 100 for arriving."
)

# %% [markdown]
# Above the break-even γ (printed above) eq. 11 as printed rewards exactly the "pause near the
# goal" the paper reports as emergent. We train with γ = 0.97, the break-even at the goal
# radius: arriving still pays, but only just, so pauses near the goal are to be expected —
# section 8 measures them. A lower γ would make arriving clearly better but shortens the
# horizon, 1/(1 − γ) steps: at 0.95, 20 steps or 2 m at full speed, too short to see past
# an obstacle standing between the robot and its goal.
#
# ### Deviations from the paper
#
# 1. **Simulator.** PyBullet instead of ROS/Gazebo. The Husky is pybullet_data's URDF under
#    velocity-controlled wheels and Coulomb wheel–ground friction (`roughnav.sim.robots.Husky`,
#    `physics_hz` physics steps per second: 120 at `paper`, 60 at `quick`, which buys env
#    steps; section 3 measures both against 240 Hz); the lidar is a 120-beam planar 360° scan
#    at 0.45 m, reduced to 20 sector minima (a VLP-16 has 16 rings; one plane suffices for solid
#    obstacles taller than the scan).
# 2. **Worlds.** Figs. 3–5 give no coordinates. Each world is one fixed layout drawn from the
#    stated ingredients (size, "sparse", "denser", "narrow passages"): solid boxes and
#    cylinders 0.8–2 m across, no hollow or thin objects (table in section 2).
# 3. **Discount.** γ = 0.97 instead of Cimurs' 0.99999, for the reason above.
# 4. **Goals.** "Gaussian around the start, radius growing": σ grows linearly from
#    `goal_sigma_start` to `goal_sigma_end` over `curriculum_episodes` episodes (lengths
#    unstated); test goals are drawn at the final σ. Goals keep 1 m from obstacles.
# 5. **Action.** v = v_max a1 with reverse allowed, as eqs. 7/10 read (Cimurs' code maps a1 to
#    [0, 1] m/s); v_max = 1 m/s and ω_max = 1 rad/s are Cimurs'.
# 6. **Budget.** `quick` trains in B only, with smaller networks and far fewer steps (the
#    config table has them); the exploration noise and the curriculum are shortened in
#    proportion. Quick also takes one gradient step per *two* env steps on batches of 80
#    (Cimurs: one per step, batches of 40 — the same number of samples per env step, but
#    half the critic, actor and target-network updates, τ unchanged): the learner costs
#    more than the simulated Husky on this CPU, so halving its steps buys env steps inside
#    the notebook's budget (the training-cost table in section 4 has the rates). Quick's TD
#    targets also sum three rewards before bootstrapping (n-step returns, n = 3, SB3's
#    `NStepReplayBuffer`; Cimurs: one), which carries the goal's reward back faster.
#    `paper` trains in A, B and C with 800-600 networks on 5 seeds, with Cimurs' ratio,
#    batch and one-step targets, at 120 Hz.
# 7. **Seeds.** The paper reports one run per world; we train several seeds and aggregate
#    with IQM and 95 % stratified-bootstrap CIs; the verdicts of section 10 use a two-level
#    bootstrap over seeds and test episodes.
#
# The deviations every measurement of this profile carries, computed from its config against
# the paper profile's (each verdict of section 10 names them):

# %%
used = analysis.deviations(config, paper_config)
print("\n".join(f"{k}. {d}" for k, d in enumerate(used, 1)))

# %% [markdown]
# ## 2. The three environments

# %%
info = pd.DataFrame(
    [
        {
            "world": i.world,
            "size (m)": f"{i.size[0]:g} x {i.size[1]:g}",
            "obstacles": i.obstacles,
            "partition walls (narrow passages)": i.partitions,
            "floor the robot's centre may use": round(i.free_share, 3),
        }
        for i in (ss.world_info(w) for w in WORLDS)
    ]
)
save_table(info, out, "environments")
display(info)
free = info.set_index("world")["floor the robot's centre may use"]
print(f"The robot's centre may use {', '.join(f'{free[w]:.0%} of {w}' for w in free.index)}: "
      f"{free.idxmax()} is the sparsest, {free.idxmin()} the most cluttered.")  # fmt: skip

# %% [markdown]
# ## 3. How much does the simulated Husky slip? χ and e from its own logs
#
# Mandow et al.'s ICR model (eqs. 2–5) relates tread speeds to body velocities through the
# ICR coordinates; χ = L / (x_ICRr − x_ICRl) is 1 for a differential drive and lower the more
# the treads slip, e ≠ 0 means asymmetry. We drive the simulated Husky on flat ground at
# 18 (v, ω) commands, log its wheel speeds and body velocities for 2 s each after 1 s of
# settling, and fit χ, e and y_ICRv by least squares (`estimate_icr_parameters`).

# %%
icr = analysis.icr_log(physics_hz=config.physics_hz)
icr_model, icr_table = analysis.icr_fit(icr)
save_table(icr_table, out, "icr_per_command")
icr_summary = pd.DataFrame(
    [
        {"parameter": "chi (eq. 4)", "fitted": icr_model.chi, "ideal differential drive": 1.0},
        {"parameter": "e (eq. 5)", "fitted": icr_model.e, "ideal differential drive": 0.0},
        {"parameter": "y_ICRv (m)", "fitted": icr_model.y_icr, "ideal differential drive": 0.0},
        {
            "parameter": "chi spread over commands (min..max)",
            "fitted": f"{icr_table['chi'].min():.3f}..{icr_table['chi'].max():.3f}",
            "ideal differential drive": "1..1",
        },
    ]
)
save_table(icr_summary, out, "icr_fit")
display(icr_summary)
display(icr_table.round(3))
chi_range = (float(icr_table["chi"].min()), float(icr_table["chi"].max()))
print(f"Fitted over all commands chi = {icr_model.chi:.3f} (1 for a differential drive) and "
      f"e = {icr_model.e:.3f}; per turning command chi runs from {chi_range[0]:.3f} to "
      f"{chi_range[1]:.3f}.")  # fmt: skip

# %% [markdown]
# Read: the treads would turn the robot about 1/χ times faster than it turns if they rolled
# without slip — Clearpath's controller widens its track by 1.875 for exactly this reason —
# and χ changes with the command, the non-stationary action→motion map the paper argues
# about.
#
# **How fine must the physics be?** The same commands at 240, 120 and 60 physics steps per
# second: χ, how far the measured yaw rate and forward speed stray from 240 Hz's, and what
# one env step costs. This profile trains at the `physics_hz` printed below.

# %%
rates = analysis.physics_rate_check()
save_table(rates, out, "physics_rate_check")
for r in rates.to_dict("records")[1:]:
    print(f"{r['physics_hz']:g} Hz: yaw rate within {r['yaw rate: max rel. diff']:.1%} of "
          f"{rates['physics_hz'].iloc[0]:g} Hz's, chi {r['chi']:.3f} "
          f"({rates['physics_hz'].iloc[0]:g} Hz: {rates['chi'].iloc[0]:.3f}), "
          f"{r['env step (ms)']:.2f} ms per env step")  # fmt: skip
print(f"this profile trains at {config.physics_hz:g} Hz")
rates.round(3)

# %% [markdown]
# ## 4. Train
#
# One Husky run per (training environment, seed), plus the ideal differential drive in B on
# the same task, budget and seeds (section 6). Gradient steps follow each episode,
# `gradient_ratio` times as many as it had steps (Cimurs: 1). A finished run is loaded, not
# retrained.

# %%
specs = train.run_specs(config, out / AGENTS_DIR)
records = run_all(specs)
cost = pd.DataFrame(
    [
        {
            "run": r["variant"],
            "seed": r["seed"],
            "steps": config.total_steps,
            "wall_s": r["wall_seconds"],
            "steps_per_s": config.total_steps / r["wall_seconds"],
        }
        for r in records
    ]
)
save_table(cost, out, "training_cost")
display(cost)
print(f"{len(cost)} runs of {config.total_steps:,} steps, {cost['wall_s'].sum() / 60:.1f} min "
      f"of training in all (as recorded when each was trained), "
      f"{cost['steps_per_s'].median():.0f} steps/s median.")  # fmt: skip

# %% [markdown]
# ### Figs. 6–8 analogues: average Q, maximum Q and critic loss
#
# Per training iteration (one per episode) the mean and the maximum of the TD targets over
# its batches, and its mean critic loss — what Cimurs' code logs — binned by steps; mean and
# min–max band over seeds.

# %%
q_stats = analysis.load_q_stats(specs)
binned_q = analysis.bin_series(q_stats, ("q_avg", "q_max", "loss"), config.total_steps)
husky_variants = [variant_name(w, "husky") for w in config.train_worlds]
# the model tested everywhere: the paper's (trained in B), else the first one trained
transfer_variant = "husky_B" if "B" in config.train_worlds else husky_variants[0]
fig = figures.plot_q_stats(binned_q, husky_variants)
save_figure(fig, out, "fig6_7_8_q_stats")
last_bin = binned_q[binned_q["timestep"] == binned_q["timestep"].max()]
end_q = last_bin.groupby("variant")[["q_avg", "loss"]].mean()
print("In the last step bin (mean over seeds): " + "; ".join(
    f"{v} average Q {end_q.loc[v, 'q_avg']:.1f}, critic loss {end_q.loc[v, 'loss']:.1f}"
    for v in husky_variants if v in end_q.index) + ".")  # fmt: skip

# %% [markdown]
# ## 5. Table I analogue
#
# "Converged" by a stated rule (`analysis.converged`): between the fourth and the last fifth
# of training the average Q moves by at most 10 % (`q_change`, the number the convergence
# claims are judged on in section 10) and the critic loss does not rise by more than 10 %.
# Q values depend on γ and the reward scale, so ours (γ = 0.97) are not on the paper's scale
# (Cimurs' γ): the Table I numbers are shown, not judged (their claim is *not tested*, with the
# reason, in section 10). Where `n_steps` > 1 (quick) the targets behind Qavg, Qmax and the
# loss are n-step returns: the same values in expectation, but each sums n sampled rewards, and
# those of exploratory actions are not corrected for.

# %%
t1_runs = analysis.table1(q_stats, records)
save_table(t1_runs, out, "table1_per_run")
t1 = analysis.table1_summary(t1_runs, facts["reported"])
save_table(t1, out, "table1")
display(t1)
display(t1_runs)  # per seed
bar = analysis.CONVERGENCE_TOLERANCE
for r in t1.to_dict("records"):
    runs = t1_runs[t1_runs["world"] == r["world"]]
    print(f"{r['world']}: Q max {r['q_max']:.1f}, Q avg {r['q_avg']:.1f}, loss {r['loss']:.1f} "
          f"(IQM of {r['seeds']} seed(s)) against the paper's {r['paper_q_max']}, "
          f"{r['paper_q_avg']}, {r['paper_loss']}; q_change per seed "
          f"{', '.join(f'{q:.3f}' for q in runs['q_change'])}, within the "
          f"{bar:.0%} bar in {(runs['q_change'] <= bar).sum()} of {len(runs)}.")  # fmt: skip

# %% [markdown]
# ## 6. Skid-steer against an ideal differential drive
#
# Same task, same budget and seeds; the only change is the robot: the Husky under contact
# physics against a body of the same size moved by eq. 1 (χ = 1, no slip). Training-episode
# success rate, return and average Q:

# %%
episodes = load_episodes(specs)
curves = analysis.training_curves(episodes, config.total_steps)
save_table(curves, out, "training_curves")
fig = figures.plot_robot_comparison(curves, binned_q)
save_figure(fig, out, "husky_vs_diffdrive_training")
end = curves[curves["timestep"] == curves["timestep"].max()].groupby("variant")["success"].mean()
print("Success of the training episodes in the last step bin (mean over seeds): "
      + ", ".join(f"{v} {s:.0%}" for v, s in end.items()) + ".")  # fmt: skip

# %% [markdown]
# ## 7. Testing: the model trained in B, in A, B and C
#
# Greedy policies, `eval_episodes` fresh episodes per agent and world (seeds disjoint from
# training, the same starts and goals for every agent), goals at the final σ of the
# curriculum. A time-out is 500 steps.

# %%
test_episodes = evaluate.episode_outcomes(evaluate.evaluate_episodes(config, specs))
save_table(test_episodes, out, "test_episodes")
per_seed = evaluate.per_seed_metrics(test_episodes)
save_table(per_seed, out, "test_per_seed")
test = analysis.aggregate(per_seed)
save_table(test, out, "test")
display(test)
inputs = evaluate.claim_inputs_per_seed(test_episodes)
save_table(inputs, out, "test_rates_per_seed")
display(inputs)  # per seed: what the verdicts of section 10 resample, episode by episode
rates = inputs[inputs["variant"] == transfer_variant].groupby("world")[["success", "collision"]]
rates = rates.mean()
print(f"The model trained in {transfer_variant[-1]} (mean over seeds): " + "; ".join(
    f"in {w} {r['success']:.0%} success, {r['collision']:.0%} collisions"
    for w, r in rates.iterrows()) + ".")  # fmt: skip

# %% [markdown]
# ### Figs. 9–11 analogues: test trajectories of the model trained in B

# %%
b_model = next(s for s in specs if s.variant == transfer_variant).run_dir / MODEL_FILE
sigma = (config.goal_sigma_start, config.goal_sigma_end)
traj = evaluate.sample_trajectories(
    b_model, n=8, seed=777, physics_hz=config.physics_hz, goal_sigma=sigma
)
fig = figures.plot_trajectories(traj)
save_figure(fig, out, "fig9_10_11_trajectories")
print(f"{len(traj['A'])} sample episodes per world: " + "; ".join(
    f"{w} " + ", ".join(f"{n} {o}" for o, n in t["outcome"].value_counts().sort_index().items())
    for w, t in traj.items()) + ".")  # fmt: skip

# %% [markdown]
# One of those runs in C, the world of narrow passages, as a 3-D replay (meshcat, one static
# HTML file beside the figures): the Husky as a box of its size (its chassis, 0.1–0.36 m above
# the ground) along its recorded poses.

# %%
runs_c = traj["C"]
shown = next((k for k, o in enumerate(runs_c["outcome"]) if o == "success"), 0)
replay = flat_episode(
    evaluate.world_layout("C"),
    runs_c.attrs["poses"][shown],
    ss.CONTROL_DT,
    [runs_c.attrs["goals"][shown]],
    size=(0.99, 0.67, 0.28),
    goal_radius=ss.GOAL_RADIUS,
    centre_above_base=0.22,
)
page = replay.save(
    out,
    "replay_C",
    title="td3_skid_steer: a test run in environment C",
    caption=f"TD3 trained in B, test episode {shown} in C: {runs_c['outcome'].iloc[shown]} "
    f"after {runs_c['steps'].iloc[shown]} steps of {ss.CONTROL_DT:g} s. Drag to orbit.",
)
Markdown(
    f"3-D replay: [{page.name}]({page.name}) ({page.stat().st_size / 1e6:.1f} MB, "
    f"{replay.commands} meshcat commands, {replay.frames} frames at {replay.rate} per s)."
)


# %% [markdown]
# ## 8. Pausing near the goal
#
# The paper saw the robot "pause near the goal before reaching it". We count, for every
# successful test episode, the time spent within 1 m of the goal before arriving; a straight
# drive at full speed spends 0.5 s there (1 m → 0.5 m at 1 m/s). `near_goal_excess_s` is the
# time beyond that.

# %%
near = test[["variant", "world", "near_goal_s", "near_goal_s_ci", "near_goal_excess_s",
             "near_goal_excess_s_ci", "time_s"]]  # fmt: skip
save_table(near, out, "pause_near_goal")
episodes_b = pd.concat([t.assign(world=w) for w, t in traj.items()], ignore_index=True)
fig = figures.plot_near_goal(episodes_b)
save_figure(fig, out, "pause_near_goal")
display(near)
home = transfer_variant[-1]  # the world the tested model was trained in
ok = test_episodes[
    (test_episodes["variant"] == transfer_variant)
    & (test_episodes["world"] == home)
    & (test_episodes["outcome"] == "success")
]
print(f"Of {len(ok)} successful test episodes of {transfer_variant} in {home}, "
      f"{ok['paused'].sum():.0f} spend more than {evaluate.PAUSE_EXCESS_S:g} s beyond a "
      f"straight drive within 1 m of the goal; the median excess is "
      f"{ok['near_goal_excess_s'].median():.2f} s." if len(ok) else
      f"{transfer_variant} reached no goal in its test episodes in {home}.")  # fmt: skip

# %% [markdown]
# ## 9. The environment sweep
#
# Training in each environment in turn is a sweep over `train_worlds` —
# `roughnav sweep td3_skid_steer --name envs` (or `make sweep PAPER=td3_skid_steer
# NAME=envs`), defined in `notebooks/td3_skid_steer.sweeps.yaml`. Every point runs this notebook
# training in one world; here we read the merged table when it exists at this profile.

# %%
merged = sweep_merge.load_merged("td3_skid_steer", profile, "envs", hint=True, config=config)
env_sweep = None
if merged is not None:
    env_sweep = analysis.sweep_table(merged)
    fig = figures.plot_env_sweep(merged)
    save_figure(fig, out, "fig6_7_8_env_sweep")
    save_table(env_sweep, out, "env_sweep_table1")
    display(env_sweep)
    print("Per training world, the converged share of seeds and the test success in its own "
          "world: " + "; ".join(f"{r['world']} {r['converged']:.0%}, {r['test_success']:.0%}"
                                for r in env_sweep.to_dict("records")) + ".")  # fmt: skip

# %% [markdown]
# ## 10. The paper against ours
#
# Every claim of `papers/td3_skid_steer.yaml` judged by the rule it carried before the run
# (`roughnav.verdicts`): the metric, the comparison and an absolute tolerance with its reason.
# Test rates carry both sources of variance: a two-level bootstrap over seeds, then test
# episodes within each seed; a convergence metric has one value per training run, and its CI
# is over seeds only (the method column says which). The per-seed values are above (sections
# 5 and 7) and, for the convergence rule, here:

# %%
q_seeds = analysis.q_changes(t1_runs, merged)
save_table(q_seeds, out, "q_change_per_seed")
display(q_seeds)
claims = verdicts.claims(facts)
measured = analysis.claim_estimates(test_episodes, q_seeds, transfer_variant, config.train_worlds)
rows = analysis.judge_claims(claims, measured, used)
paper_rows = []  # the paper profile's budgets, where measured: rows of their own
paper_sweep = sweep_merge.load_merged("td3_skid_steer", "paper", "envs_paper", config=paper_config)
if paper_sweep is not None:
    paper_rows = analysis.judge_claims(
        claims,
        analysis.sweep_estimates(paper_sweep),
        analysis.deviations(paper_config, paper_config),
        label="the paper profile's budgets, envs_paper sweep",
        measured_only=True,
    )
table = verdicts.verdict_table(rows + paper_rows)
verdicts.save(table, out, "reported_vs_ours")
verdicts.show(table)
tally = table["verdict"].value_counts()
print(f"{len(table)} rows: " + ", ".join(f"{n} {v}" for v, n in tally.items()) + "."
      + ("" if paper_sweep is not None else " The paper profile's budgets have not been measured "
         "(no envs_paper sweep), so no row is the paper's own training."))  # fmt: skip


# %%
def iqm(variant: str, world: str, metric: str) -> Estimate:
    """The IQM over seeds of a per-seed test metric, as metrics.json has always recorded it."""
    part = per_seed[(per_seed["variant"] == variant) & (per_seed["world"] == world)]
    values = part[metric].dropna().to_numpy()
    nan = float("nan")
    return interval_estimate(values) if len(values) else Estimate(nan, nan, nan, 0)


transfer = {w: (iqm(transfer_variant, w, "success"), iqm(transfer_variant, w, "collision"))
            for w in WORLDS}  # fmt: skip
success_b = transfer["B"][0]  # the tested model's success in B, the headline
trained = set(per_seed["variant"])
write_metrics(
    out,
    {
        **{f"success_{w}": transfer[w][0].value for w in WORLDS},
        **{f"collision_{w}": transfer[w][1].value for w in WORLDS},
        "chi": icr_model.chi,
        "e": icr_model.e,
        "near_goal_excess_s": iqm(transfer_variant, home, "near_goal_excess_s").value,
        **({"success_diffdrive_B": iqm("diffdrive_B", "B", "success").value}
           if "diffdrive_B" in trained else {}),
    },
    headline="success_B",
    ci=(success_b.low, success_b.high),
    sweep_metrics=analysis.sweep_rows(per_seed, t1_runs, binned_q),
)  # fmt: skip
causes = analysis.likely_causes(test_episodes, config, paper_config, chi_range)
paper_causes = analysis.likely_causes(test_episodes.iloc[:0], paper_config, paper_config, chi_range)
found = analysis.found_paragraphs(rows, causes) + analysis.found_paragraphs(
    paper_rows, paper_causes
)
Markdown(verdicts.found_section(found, table))

# %% [markdown]
# ## Going further
#
# Open questions, each a change of a few lines and a run at the quick profile.
#
# 1. Train with Cimurs' γ = 0.99999 (`overrides={"gamma": 0.99999}`): does the agent still
#    arrive, or does it stop short as section 1 predicts?
# 2. Swap the physics for the ICR kinematic model (`ss.SkidSteerNavEnv(robot="icr",
#    icr_model=icr_model)` with the χ fitted in section 3): how close are the learning curves
#    to the Husky's, at what fraction of the cost per step?
# 3. Lower the wheel friction (`roughnav.sim.robots.Husky(wheel_friction=0.5)`): how do χ
#    and the success rate change?

# %% [markdown]
# ## Exercises that check themselves
#
# Each exercise ends in a cell that checks your answer against the package's own code (the
# env's reward, the learner's target, the robot's kinematics) and says what to look at when it
# is not right yet. Replace the `None` and run the cell; it never stops the notebook. An
# instructor runs the notebook with `solutions=True` (papermill `-p solutions True`) to see
# every check pass with the answers of `roughnav/papers/td3_skid_steer/solutions.py`.
#
# **Exercise 1 (the eq. 11 reward by hand).** A step ends 2.0 m from the goal with a heading
# error of 0.5 rad, commanding v = 0.8 m/s and ω = −0.4 rad/s, without arriving or colliding.
# What does eq. 11 pay?

# %%
answer_1 = None  # a number
exercises.check("td3_skid_steer", "eq11_reward", answer_1, solutions=solutions, out_dir=out)

# %% [markdown]
# **Exercise 2 (the discount that makes lingering pay).** Section 1 says that with the paper's
# γ a robot that stops 0.5 m short of the goal, facing it, out-earns one that arrives (+100,
# once). Below which γ does arriving pay more? Give the γ at which the two are worth the same.

# %%
answer_2 = None  # a number in (0, 1)
exercises.check("td3_skid_steer", "break_even_gamma", answer_2, solutions=solutions,
                out_dir=out)  # fmt: skip

# %% [markdown]
# **Exercise 3 (skid-steer kinematics).** For v = 0.5 m/s and ω = 1.0 rad/s, what wheel
# angular speeds (rad/s) does the Husky command on its left and right side? Give
# `(left, right)`.

# %%
answer_3 = None  # a pair of numbers
exercises.check("td3_skid_steer", "wheel_speeds", answer_3, solutions=solutions, out_dir=out)
