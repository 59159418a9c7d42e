"""td3_skid_steer's tables and analyses: the test table's aggregation, eq. 11's value of
stopping short, the flat-ground ICR experiment (how much the simulated Husky slips) and the
physics-rate check, the Q statistics of training placed at their env steps, the convergence
rule and Table I, the training curves, what a sweep point reports and the sweep's Table I, and
the estimates the claims of ``papers/td3_skid_steer.yaml`` are judged on (two-level CIs over
seeds and test episodes where there are episodes), with the deviations they were measured with
and the likely causes the "What we found" section names.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from roughnav.envs.skid_steer import CONTROL_DT, OMEGA_MAX, V_MAX, lingering_value
from roughnav.envs.timing import time_env_steps
from roughnav.evaluation import (
    Estimate,
    aggregate_seeds,
    interval_estimate,
    seed_groups,
    two_level_bootstrap,
    two_level_difference,
)
from roughnav.experiment import EPISODES_FILE, RunSpec
from roughnav.papers.td3_skid_steer.config import (
    Q_STATS_FILE,
    WORLDS,
    Td3SkidSteerConfig,
    Td3SkidSteerParams,
    variant_name,
)
from roughnav.sim.robots import Husky, IcrKinematicModel, estimate_icr_parameters
from roughnav.sim.world import World
from roughnav.verdicts import NOT_REPRODUCED, Claim, Row, assess_all, found_paragraph

# -- the test table ------------------------------------------------------------------------


METRICS = ("success", "collision", "timeout", "time_s", "path_m", "near_goal_s",
           "near_goal_excess_s")  # fmt: skip


def aggregate(per_seed: pd.DataFrame, by: tuple[str, ...] = ("variant", "world")) -> pd.DataFrame:
    """IQM over seeds with a 95 % stratified-bootstrap CI for every metric."""
    return aggregate_seeds(per_seed, METRICS, by, count=("episodes_per_seed", "episodes"))


# -- eq. 11 and the discount factor ----------------------------------------------------------


EQ11_GAMMAS = (0.9, 0.95, 0.97, 0.99, 0.99999)
"""The discount factors of the eq. 11 table: from short horizons to Cimurs' 0.99999."""


def eq11_table(
    gammas: Sequence[float] = EQ11_GAMMAS, distances: Sequence[float] = (0.55, 1.0)
) -> pd.DataFrame:
    """Per γ: the horizon 1/(1 − γ) in steps, the discounted value of standing still facing
    the goal at each distance forever (:func:`~roughnav.envs.skid_steer.lingering_value`),
    and the +100 that arriving pays once."""
    return pd.DataFrame(
        [
            {
                "gamma": g,
                "horizon 1/(1-gamma) (steps)": 1 / (1 - g),
                **{f"value of standing at {d} m": lingering_value(g, d) for d in distances},
                "arriving": 100.0,
            }
            for g in gammas
        ]
    )


def eq11_display(table: pd.DataFrame) -> pd.DataFrame:
    """:func:`eq11_table` as text, each number to its precision: γ with every digit it has
    (0.99999 stays 0.99999), horizons and values to 0.1 with thousands separated."""
    out = table.astype(object)
    for col in table.columns:
        fmt = "{:g}" if col == "gamma" else "{:,.1f}"
        out[col] = [fmt.format(x) for x in table[col]]
    return out


# -- the skid-steer analysis ----------------------------------------------------------------


ICR_COMMANDS = (
    *((v, w) for v in (0.0, 0.3, 0.6, 0.9) for w in (-1.0, -0.5, 0.5, 1.0)),
    (0.5, 0.0),
    (1.0, 0.0),
)
"""The (v, ω) commands of the flat-ground ICR experiment: straight runs, arcs, spins."""


def icr_log(
    commands: tuple[tuple[float, float], ...] = ICR_COMMANDS,
    settle_s: float = 1.0,
    log_s: float = 2.0,
    physics_hz: float = 120.0,
) -> pd.DataFrame:
    """Drive the simulated Husky on flat ground at each (v, ω) command; log tread speeds (wheel
    speed × radius, from the joint states) and body velocities every control step.

    Each command starts from rest at the origin, settles for ``settle_s`` and is logged for
    ``log_s``. Columns: ``v_cmd``, ``omega_cmd``, ``v_left``, ``v_right`` (m/s), ``v``,
    ``v_lat`` (body frame, leftward), ``omega`` (rad/s).
    """
    world = World(physics_hz=physics_hz, substeps=round(physics_hz * CONTROL_DT))
    rows = []
    try:
        world.add_ground()
        husky = Husky(world, v_max=V_MAX, omega_max=OMEGA_MAX)
        for v_cmd, w_cmd in commands:
            husky.reset(0.0, 0.0, 0.0)
            husky.apply(v_cmd, w_cmd)
            for k in range(round((settle_s + log_s) / CONTROL_DT)):
                world.step()
                if k * CONTROL_DT < settle_s:
                    continue
                s = husky.state()
                left, right = husky.wheel_speeds_measured()
                c, sn = math.cos(s.yaw), math.sin(s.yaw)
                rows.append(
                    {
                        "v_cmd": v_cmd,
                        "omega_cmd": w_cmd,
                        "v_left": left * husky.wheel_radius,
                        "v_right": right * husky.wheel_radius,
                        "v": c * s.lin_vel[0] + sn * s.lin_vel[1],
                        "v_lat": -sn * s.lin_vel[0] + c * s.lin_vel[1],
                        "omega": s.ang_vel[2],
                    }
                )
    finally:
        world.close()
    return pd.DataFrame(rows)


def icr_fit(log: pd.DataFrame) -> tuple[IcrKinematicModel, pd.DataFrame]:
    """χ, e and y_ICRv (eqs. 4-5) fitted to the whole log, and per command (turning ones),
    with the yaw-rate error of the ideal differential drive (eq. 1) on the same treads."""

    def fit(g: pd.DataFrame) -> IcrKinematicModel:
        return estimate_icr_parameters(
            g["v_left"], g["v_right"], g["v"], g["omega"], track_width=Husky.TRACK_WIDTH,
            v_lateral=g["v_lat"],
        )  # fmt: skip

    overall = fit(log)
    rows = []
    for (v_cmd, w_cmd), g in log.groupby(["v_cmd", "omega_cmd"], sort=False):
        ideal_omega = (g["v_right"] - g["v_left"]) / Husky.TRACK_WIDTH
        row = {
            "v_cmd": v_cmd,
            "omega_cmd": w_cmd,
            "v_measured": g["v"].mean(),
            "omega_measured": g["omega"].mean(),
            "omega_std": g["omega"].std(),
            "v_lat_measured": g["v_lat"].mean(),
            "omega_ideal_diffdrive": ideal_omega.mean(),
        }
        if w_cmd != 0.0:
            part = fit(g)
            row.update(chi=part.chi, e=part.e, y_icr=part.y_icr)
        rows.append(row)
    return overall, pd.DataFrame(rows)


def physics_rate_check(rates: tuple[float, ...] = (240.0, 120.0, 60.0)) -> pd.DataFrame:
    """The Husky's flat-ground response at each physics rate against the first (the finest):
    per rate, χ fitted to its ICR log (:func:`icr_log`), the largest and the mean relative
    difference of the measured yaw rate from the first rate's over the commands where that
    turns the robot (|ω| > 0.1 rad/s), the same for the forward speed where it drives
    (|v| > 0.1 m/s), and the cost of one env step in B (ms, ``step()`` alone over 300 seeded
    random actions: :func:`roughnav.envs.timing.time_env_steps`)."""

    def response(log: pd.DataFrame) -> pd.DataFrame:
        return log.groupby(["v_cmd", "omega_cmd"])[["v", "omega"]].mean()

    def rel_diff(got: pd.Series, ref: pd.Series, where: pd.Series) -> pd.Series:
        return ((got[where] - ref[where]) / ref[where]).abs()

    logs = {hz: icr_log(physics_hz=hz) for hz in rates}
    ref = response(logs[rates[0]])
    turning, moving = ref["omega"].abs() > 0.1, ref["v"].abs() > 0.1
    rows = []
    for hz, log in logs.items():
        got = response(log)
        if not got.index.equals(ref.index):
            raise ValueError(f"the {hz:g} Hz log has other commands than the {rates[0]:g} Hz one")
        d_omega = rel_diff(got["omega"], ref["omega"], turning)
        d_v = rel_diff(got["v"], ref["v"], moving)
        timing = time_env_steps("roughnav/SkidSteerNav-v0", 300, floor=False, world="B",
                                robot="husky", physics_hz=hz)  # fmt: skip
        step_ms = 1e3 / timing["steps_per_s"]
        rows.append(
            {
                "physics_hz": hz,
                "steps per action": round(hz * CONTROL_DT),
                "chi": icr_fit(log)[0].chi,
                "yaw rate: max rel. diff": float(d_omega.max()),
                "yaw rate: mean rel. diff": float(d_omega.mean()),
                "speed: max rel. diff": float(d_v.max()),
                "speed: mean rel. diff": float(d_v.mean()),
                "env step (ms)": step_ms,
            }
        )
    return pd.DataFrame(rows)


# -- training statistics and Table I -------------------------------------------------------


def load_q_stats(specs: list[RunSpec]) -> pd.DataFrame:
    """Every run's Q statistics (one row per training iteration) with variant, seed, world,
    robot and ``timestep``: the environment step at which the iteration ran."""
    frames = []
    for s in specs:
        p = s.params
        assert isinstance(p, Td3SkidSteerParams)
        df = pd.read_csv(s.run_dir / Q_STATS_FILE)
        episodes = pd.read_csv(s.run_dir / EPISODES_FILE)
        steps = iteration_steps(df, episodes, p.learning_starts)
        frames.append(df.assign(variant=s.variant, seed=s.seed, world=p.world,
                                robot=p.robot, timestep=steps))  # fmt: skip
    return pd.concat(frames, ignore_index=True)


def iteration_steps(
    q_stats: pd.DataFrame, episodes: pd.DataFrame, learning_starts: int
) -> np.ndarray:
    """The environment step of each training iteration of one run.

    SB3 trains once at the end of every episode that ends after ``learning_starts`` steps
    (``train_freq=(1, "episode")``), so the iterations are those episodes, in order, and each
    ran at its episode's final step. Gradient steps (``updates``) count env steps only when
    there is one per env step (``gradient_ratio`` 1); quick takes one per two.
    """
    trained = episodes["timestep"].to_numpy()
    trained = trained[trained > learning_starts]
    if len(trained) != len(q_stats):
        raise ValueError(f"{len(q_stats)} training iterations but {len(trained)} episodes "
                         f"ended after the {learning_starts}-step warm-up")  # fmt: skip
    return trained


def _step_bins(timesteps: npt.ArrayLike, total_steps: int, bins: int) -> np.ndarray:
    """Each step rounded up to its bin's end (bins of total_steps / bins); an episode that
    ends past ``total_steps`` (training stops at an episode's end) counts in the last bin."""
    width = max(total_steps / bins, 1.0)
    k = np.clip(np.ceil(np.asarray(timesteps) / width), 1, bins)
    return np.round(k * width).astype(int)


def bin_series(df: pd.DataFrame, columns: tuple[str, ...], total_steps: int, bins: int = 30
               ) -> pd.DataFrame:  # fmt: skip
    """Per (variant, seed, step bin) the mean of ``columns``; bins of total_steps / bins."""
    out = df.copy()
    out["timestep"] = _step_bins(out["timestep"], total_steps, bins)
    keys = ["variant", "seed", "timestep"]
    return out.groupby(keys)[list(columns)].mean().reset_index()


CONVERGENCE_WINDOW = 0.2


CONVERGENCE_TOLERANCE = 0.1


def converged(stats: pd.DataFrame) -> dict[str, Any]:
    """The convergence criterion of our Table I, for one run's Q statistics.

    Split the training iterations by step into fifths. The run has converged when, between the
    fourth and the last fifth, (1) the average Q changed by at most 10 % of the last fifth's
    magnitude (at least 1), and (2) the critic loss did not rise by more than 10 %. The paper
    judges convergence by eye from the same three curves (Figs. 6-8: Q values "stabilized",
    loss "decreased steadily"); this turns that reading into a rule.
    """
    s = stats.sort_values("timestep")
    t = s["timestep"].to_numpy()
    end = t.max() if len(t) else 0
    last = s[t > end * (1 - CONVERGENCE_WINDOW)]
    prev = s[(t > end * (1 - 2 * CONVERGENCE_WINDOW)) & (t <= end * (1 - CONVERGENCE_WINDOW))]
    if len(last) == 0 or len(prev) == 0:
        return {"q_change": float("nan"), "loss_ratio": float("nan"), "converged": False}
    q_last, q_prev = last["q_avg"].mean(), prev["q_avg"].mean()
    q_change = abs(q_last - q_prev) / max(abs(q_last), 1.0)
    loss_ratio = last["loss"].mean() / max(prev["loss"].mean(), 1e-9)
    ok = bool(q_change <= CONVERGENCE_TOLERANCE and loss_ratio <= 1 + CONVERGENCE_TOLERANCE)
    return {"q_change": float(q_change), "loss_ratio": float(np.round(loss_ratio, 6)),
            "converged": ok}  # fmt: skip


def table1(q_stats: pd.DataFrame, records: list[dict[str, Any]]) -> pd.DataFrame:
    """Per Husky run: wall time, steps, final Qmax / Qavg / loss (means over the last fifth of
    training) and the convergence verdict of :func:`converged`."""
    wall = {(r["variant"], r["seed"]): r["wall_seconds"] for r in records}
    rows = []
    husky = q_stats[q_stats["robot"] == "husky"]
    for (variant, seed), g in husky.groupby(["variant", "seed"], sort=False):
        end = g["timestep"].max()
        last = g[g["timestep"] > end * (1 - CONVERGENCE_WINDOW)]
        rows.append(
            {
                "world": g["world"].iloc[0],
                "seed": seed,
                "wall_h": wall[(variant, seed)] / 3600,
                "steps": int(end),
                "q_max": last["q_max"].mean(),
                "q_avg": last["q_avg"].mean(),
                "loss": last["loss"].mean(),
                **converged(g),
            }
        )
    return pd.DataFrame(rows)


def table1_summary(per_run: pd.DataFrame, reported: dict[str, Any]) -> pd.DataFrame:
    """Per environment: our IQM over seeds beside the paper's Table I row."""
    rows = []
    for world, g in per_run.groupby("world", sort=True):
        row: dict[str, Any] = {"world": world, "seeds": len(g)}
        for col in ("wall_h", "q_max", "q_avg", "loss"):
            est = interval_estimate(g[col].to_numpy(), metric="iqm")
            row[col] = est.value
            row[f"{col}_ci"] = f"[{est.low:.3g}, {est.high:.3g}]"
        row["steps"] = int(g["steps"].median())
        row["converged_share"] = float(g["converged"].mean())
        paper = reported["table1"][world]
        row.update({f"paper_{k}": v for k, v in paper.items() if k != "source"})
        rows.append(row)
    return pd.DataFrame(rows)


# -- training curves ------------------------------------------------------------------------


def training_curves(episodes: pd.DataFrame, total_steps: int, bins: int = 30) -> pd.DataFrame:
    """Per (variant, seed, step bin): mean episode return, success / collision rates and the
    goal sigma of the curriculum."""
    df = episodes.copy()
    df["timestep"] = _step_bins(df["timestep"], total_steps, bins)
    return (
        df.groupby(["variant", "seed", "timestep"])
        .agg(
            ret=("return", "mean"),
            success=("success", "mean"),
            collision=("collision", "mean"),
            goal_sigma=("goal_sigma", "mean"),
            near_goal_s=("near_goal_steps", "mean"),
        )
        .reset_index()
        .rename(columns={"ret": "return"})
    )


# -- sweeps ---------------------------------------------------------------------------------


def sweep_rows(per_seed: pd.DataFrame, table1_runs: pd.DataFrame, binned_q: pd.DataFrame
               ) -> list[dict[str, Any]]:  # fmt: skip
    """What a sweep point reports (``metrics.json`` ``sweep_metrics``): per Husky run its
    test success and collision rate in every environment, its Table I numbers with the
    convergence rule's ``q_change``, and its binned Q statistics (``timestep`` rows)."""
    rows: list[dict[str, Any]] = []
    for r in per_seed.to_dict("records"):
        base = {"variant": r["variant"], "seed": int(r["seed"]), "world": r["world"]}
        rows.append({"metric": "test_success", "value": float(r["success"]), **base})
        rows.append({"metric": "test_collision", "value": float(r["collision"]), **base})
    for r in table1_runs.to_dict("records"):
        base = {"variant": variant_name(r["world"], "husky"), "seed": int(r["seed"]),
                "world": r["world"]}  # fmt: skip
        for metric in ("wall_h", "q_max", "q_avg", "loss", "q_change", "converged"):
            rows.append({"metric": f"final_{metric}", "value": float(r[metric]), **base})
    husky = binned_q[binned_q["variant"].str.startswith("husky_")]
    for r in husky.to_dict("records"):
        base = {"variant": r["variant"], "seed": int(r["seed"]), "world": r["variant"][-1],
                "timestep": int(r["timestep"])}  # fmt: skip
        rows.extend({"metric": m, "value": float(r[m]), **base} for m in ("q_avg", "q_max", "loss"))
    return rows


def sweep_table(merged: pd.DataFrame) -> pd.DataFrame:
    """The environment sweep as a Table I: per training environment, IQM over seeds of the
    final Q statistics, the converged share, and test success in its own environment."""
    rows = []
    own = merged[merged["variant"] == "husky_" + merged["world"].astype(str)]
    for world, g in own.groupby("world", sort=True):
        row: dict[str, Any] = {"world": world}
        for metric in ("final_wall_h", "final_q_max", "final_q_avg", "final_loss",
                       "final_converged", "test_success"):  # fmt: skip
            values = g.loc[(g["metric"] == metric) & g["timestep"].isna(), "value"] \
                if "timestep" in g else g.loc[g["metric"] == metric, "value"]  # fmt: skip
            if len(values) == 0:
                continue
            est = interval_estimate(values.to_numpy(), metric="iqm")
            row[metric.removeprefix("final_")] = est.value
            row[f"{metric.removeprefix('final_')}_ci"] = f"[{est.low:.3g}, {est.high:.3g}]"
            row["seeds"] = len(values)
        rows.append(row)
    return pd.DataFrame(rows)


def sweep_table1_runs(merged: pd.DataFrame) -> pd.DataFrame:
    """The environment sweep's Table I numbers per run (world, seed, wall_h, q_max, q_avg,
    loss, converged), in the layout of :func:`table1`."""
    own = merged[(merged["variant"] == "husky_" + merged["world"].astype(str))
                 & merged["metric"].str.startswith("final_")]  # fmt: skip
    if "timestep" in own:
        own = own[own["timestep"].isna()]
    wide = own.assign(metric=own["metric"].str.removeprefix("final_")).pivot_table(
        index=["world", "seed"], columns="metric", values="value"
    )
    wide = wide.reset_index()
    wide["converged"] = wide["converged"].astype(bool)
    return wide


def sweep_q_change(merged: pd.DataFrame) -> pd.DataFrame:
    """Per (world, seed) of an environment sweep's merged table, the Husky trained in that
    world: ``q_change`` of :func:`converged` (its ``final_q_change`` row; for a sweep run
    before that row existed, :func:`converged` applied to the point's binned Q curves) and
    ``source``, which of the two it is."""
    own = merged[merged["variant"] == "husky_" + merged["world"].astype(str)]
    timed = own["timestep"].notna() if "timestep" in own else pd.Series(False, index=own.index)
    rows = []
    for (world, seed), g in own.groupby(["world", "seed"], sort=True):
        final = g.loc[(g["metric"] == "final_q_change") & ~timed[g.index], "value"]
        curves = g[timed[g.index] & g["metric"].isin(["q_avg", "loss"])]
        if len(final):
            q, source = float(final.iloc[0]), "envs sweep"
        elif len(curves):
            wide = curves.pivot_table(index="timestep", columns="metric", values="value")
            q = converged(wide.reset_index())["q_change"]
            source = "envs sweep, from its binned Q curves"
        else:
            continue
        rows.append({"world": world, "seed": int(seed), "q_change": q, "source": source})
    return pd.DataFrame(rows, columns=["world", "seed", "q_change", "source"])


def q_changes(table1_runs: pd.DataFrame, merged: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per (world, seed): the convergence rule's ``q_change`` with its ``source``: this run's
    Table I (:func:`table1`) for the worlds trained here, an environment sweep's
    (:func:`sweep_q_change`) for the others."""
    ours = table1_runs[["world", "seed", "q_change"]].assign(source="this run")
    if merged is None:
        return ours.reset_index(drop=True)
    swept = sweep_q_change(merged)
    both = pd.concat([ours, swept[~swept["world"].isin(ours["world"])]], ignore_index=True)
    return both.sort_values(["world", "seed"], ignore_index=True)


# -- the claims' estimates and verdicts -----------------------------------------------------


CIMURS_GAMMA = 0.99999
"""Cimurs' discount factor (the paper states none; deviation 3 of the notebook)."""
TRAINING_BUDGET = ("total_steps", "net_arch", "batch_size", "gradient_ratio", "n_steps",
                   "expl_decay_steps", "curriculum_episodes", "physics_hz")  # fmt: skip
"""The config fields a profile shrinks that shape what the agent learns (deviation 6)."""
STANDING_DEVIATIONS = (
    "PyBullet and a planar lidar, not Gazebo and a VLP-16 (deviation 1)",
    "our own layouts of the three worlds (deviation 2)",
)
"""The deviations of every profile (the notebook's list explains each)."""


def deviations(config: Td3SkidSteerConfig, paper_config: Td3SkidSteerConfig) -> list[str]:
    """The deviations from the paper every measurement of ``config``'s agents carries: the
    standing ones, γ where it is not Cimurs', reversing (Cimurs drives forward only), and
    each field of :data:`TRAINING_BUDGET` that differs from ``paper_config`` (the paper
    profile), with both values. No entry holds a semicolon (verdicts join them with one)."""
    out = list(STANDING_DEVIATIONS)
    if config.gamma != CIMURS_GAMMA:
        out.append(f"gamma {config.gamma:g}, not Cimurs' {CIMURS_GAMMA:g} (deviation 3)")
    out.append("reverse allowed (deviation 5)")
    smaller = []
    for name in TRAINING_BUDGET:
        ours, paper = getattr(config, name), getattr(paper_config, name)
        if ours != paper:
            smaller.append(f"{name} {_text(ours)} vs {_text(paper)}")
    if smaller:
        out.append(f"this profile's training budget vs the paper profile's (deviation 6): "
                   f"{', '.join(smaller)}")  # fmt: skip
    return out


def _text(value: Any) -> str:
    return "x".join(map(str, value)) if isinstance(value, tuple) else f"{value:g}"


def per_seed_estimate(values: Sequence[float] | np.ndarray, what: str) -> Estimate:
    """The mean over seeds of one value per training run (``what`` says which) with a
    bootstrap CI over the seeds; its ``method`` says that there are no episodes in it."""
    est = interval_estimate(np.asarray(values, dtype=float), metric="mean")
    return replace(est, method=f"per-seed values only ({what}; no episodes): {est.method}")


def _episodes_of(outcomes: pd.DataFrame, variant: str, world: str) -> pd.DataFrame:
    return outcomes[(outcomes["variant"] == variant) & (outcomes["world"] == world)]


def claim_estimates(
    outcomes: pd.DataFrame,
    q_changes: pd.DataFrame,
    tested_variant: str,
    train_worlds: Sequence[str],
) -> dict[str, Estimate | str]:
    """Each claim's metric (``rule.metric`` of ``papers/td3_skid_steer.yaml``): an estimate,
    or the reason it is missing.

    - ``q_change_<world>``: :func:`converged`'s q_change of the Husky trained in that world,
      one per seed (``q_changes``: world, seed, q_change, source), mean over seeds;
    - ``transfer_success_<world>``, ``transfer_collision_<world>``: the Husky trained in B
      tested in that world, two-level bootstrap over seeds and test episodes;
    - ``success_diffdrive_minus_husky_B``: test success in B, the ideal differential drive
      minus the Husky, the two groups resampled independently;
    - ``pause_share``: of ``tested_variant``'s successes in its own world, the share that
      pauses (``paused`` of :func:`~roughnav.papers.td3_skid_steer.evaluate.episode_outcomes`),
      two-level bootstrap.
    """
    here = ", ".join(train_worlds)
    out: dict[str, Estimate | str] = {}
    for world in WORLDS:
        runs = q_changes[q_changes["world"] == world]
        part = runs[runs["q_change"].notna()]
        sources = " and ".join(sorted(set(part["source"])))
        out[f"q_change_{world}"] = (
            per_seed_estimate(part["q_change"], f"one q_change per run in {world}, {sources}")
            if len(part)
            else f"the {len(runs)} run(s) trained in {world} are too short for the convergence "
            "rule (no training iterations in the fourth or the last fifth)"
            if len(runs)
            else f"no Husky trained in {world}: this run trains in {here}, and no envs sweep "
            f"at this profile has a run in {world}"
        )
    no_b = f"no Husky trained in B: this run trains in {here}"
    for world in WORLDS:
        for what in ("success", "collision"):
            groups = seed_groups(_episodes_of(outcomes, "husky_B", world), what)
            out[f"transfer_{what}_{world}"] = two_level_bootstrap(groups) if groups else no_b
    husky = seed_groups(_episodes_of(outcomes, "husky_B", "B"), "success")
    ideal = seed_groups(_episodes_of(outcomes, "diffdrive_B", "B"), "success")
    out["success_diffdrive_minus_husky_B"] = (
        two_level_difference(ideal, husky)
        if husky and ideal
        else "the Husky and the ideal differential drive are not both trained in B in this run"
    )
    home = tested_variant.split("_")[-1]
    paused = seed_groups(_episodes_of(outcomes, tested_variant, home), "paused")
    out["pause_share"] = (
        two_level_bootstrap(paused)
        if paused
        else f"{tested_variant} reached no goal in its test episodes in {home}"
    )
    return out


def sweep_estimates(merged: pd.DataFrame) -> dict[str, Estimate]:
    """The claims' metrics an environment sweep's merged table measures, per seed only (its
    points report one number per run): ``q_change_<world>`` (:func:`sweep_q_change`) and
    the transfer rates of the Husky trained in B (``test_success``, ``test_collision``)."""
    out: dict[str, Estimate] = {}
    q = sweep_q_change(merged)
    for world, g in q.groupby("world", sort=True):
        out[f"q_change_{world}"] = per_seed_estimate(
            g["q_change"], f"one q_change per run trained in {world}, from the sweep"
        )
    untimed = merged[merged["timestep"].isna()] if "timestep" in merged else merged
    b = untimed[untimed["variant"] == "husky_B"]
    for world in WORLDS:
        for what in ("success", "collision"):
            values = b.loc[(b["world"] == world) & (b["metric"] == f"test_{what}"), "value"]
            if len(values):
                out[f"transfer_{what}_{world}"] = per_seed_estimate(
                    values, f"one test {what} rate per seed, from the sweep's merged table"
                )
    return out


def judge_claims(
    claims: Mapping[str, Claim],
    measured: Mapping[str, Estimate | str],
    deviations: Sequence[str] = (),
    *,
    label: str = "",
    measured_only: bool = False,
) -> list[Row]:
    """Every claim judged by its rule on ``measured[rule.metric]`` (:func:`claim_estimates`)
    with the run's ``deviations``; a text there, or no entry, is why it is not tested. With
    ``measured_only`` (a labelled row set, e.g. the paper profile's sweep) only the claims
    with an estimate (:func:`roughnav.verdicts.assess_all`)."""
    return assess_all(claims, measured, deviations, label=label, measured_only=measured_only)


_Q_CELLS = "section 5 (Table I analogue), section 10's per-seed q_change table and the Figs. 6-8 "
_SEEN = {
    "converges": _Q_CELLS + "analogue (fig6_7_8_q_stats; fig6_7_8_env_sweep of section 9 for "
    "worlds trained in the envs sweep)",
    "not_converged": _Q_CELLS + "analogue of the envs sweep (section 9, fig6_7_8_env_sweep)",
    "table1": "section 5 (Table I analogue, our numbers beside the paper's)",
    "transfer": "section 7 (the test table and its per-seed values) and the Figs. 9-11 analogue "
    "(fig9_10_11_trajectories)",
    "skid": "section 6 (husky_vs_diffdrive_training) and section 7's test tables",
    "pauses": "section 8 (pause_near_goal) and section 1's eq. 11 table",
}
"""Where the notebook shows a claim's evidence, by the first word of the claim's id."""


def likely_causes(
    outcomes: pd.DataFrame,
    config: Td3SkidSteerConfig,
    paper_config: Td3SkidSteerConfig,
    chi_range: tuple[float, float],
) -> dict[str, str]:
    """For each testable claim, the most likely cause were it not reproduced, from the
    numbers: the training budget against the paper profile's, γ against Cimurs', the test
    outcomes of the Husky trained in B per world where ``outcomes`` has them, the slip fitted
    in section 3 (``chi_range``: min and max χ over the commands)."""
    steps, paper_steps = config.total_steps, paper_config.total_steps
    budget = (
        f"training stops after {steps:,} steps, {steps / paper_steps:.0%} of the paper "
        f"profile's {paper_steps:,}, while the average Q is still moving"
        if steps < paper_steps
        else f"even at the paper profile's {steps:,} steps the average Q is still moving"
    )
    horizon, cimurs = 1 / (1 - config.gamma), 1 / (1 - CIMURS_GAMMA)
    causes = {
        "converges_B": budget,
        "converges_C": budget,
        "not_converged_A": (
            f"with gamma {config.gamma:g} a Q value sums about {horizon:.0f} steps of reward, "
            "so it settles in any world once the policy does; Cimurs' gamma "
            f"{CIMURS_GAMMA:g} sums about {cimurs:,.0f}, and in the sparse world A, where "
            "episodes run longest, the paper's Q had the most to accumulate"
        ),
        "skid_steer_harder": (
            f"the simulated Husky's slip is nearly a fixed gain (chi {chi_range[0]:.2f} to "
            f"{chi_range[1]:.2f} over the commands of section 3), which the policy absorbs as "
            "it would a slower turn rate"
        ),
        "pauses_near_goal": (
            f"with gamma {config.gamma:g} standing 0.55 m from the goal is worth "
            f"{lingering_value(config.gamma, 0.55):.0f} against 100 for arriving, so "
            f"lingering barely pays; Cimurs' {CIMURS_GAMMA:g} makes it worth "
            f"{lingering_value(CIMURS_GAMMA, 0.55):,.0f}, which is where a pause would come from"
        ),
    }
    for world in WORLDS:
        part = _episodes_of(outcomes, "husky_B", world)
        where = "trained in B only" + ("" if world == "B" else f", never in {world}")
        tally = f"the model was {where}, for {steps:,} steps"
        if not part.empty:
            rates = part.groupby("seed")[["collision", "timeout"]].mean().mean()
            tally = (
                f"in {world} {rates['collision']:.0%} of the test episodes end in a collision "
                f"and {rates['timeout']:.0%} time out; {tally}"
            )
        causes[f"transfer_success_{world}"] = tally
        causes[f"transfer_collision_{world}"] = tally
    return causes


def found_paragraphs(rows: Sequence[Row], causes: Mapping[str, str]) -> list[str]:
    """One "What we found" paragraph per row (:func:`roughnav.verdicts.found_paragraph`): the
    cause from ``causes`` (:func:`likely_causes`) where not reproduced, and where the
    notebook shows its evidence."""
    return [
        found_paragraph(
            row,
            cause=causes.get(row.claim.id) if row.verdict.verdict == NOT_REPRODUCED else None,
            see=_SEEN.get(row.claim.id.split("_")[0]),
        )
        for row in rows
    ]
