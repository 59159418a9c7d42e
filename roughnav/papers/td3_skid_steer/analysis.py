"""td3_skid_steer's tables and analyses: the test table's aggregation, the flat-ground ICR
experiment (how much the simulated Husky slips) and the physics-rate check, the Q statistics
of training placed at their env steps, the convergence rule and Table I, the training curves,
and what a sweep point reports and the sweep's Table I.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from roughnav.envs.skid_steer import CONTROL_DT, OMEGA_MAX, V_MAX
from roughnav.envs.timing import time_env_steps
from roughnav.evaluation import aggregate_seeds, interval_estimate
from roughnav.experiment import EPISODES_FILE, RunSpec
from roughnav.papers.td3_skid_steer.config import Q_STATS_FILE, Td3SkidSteerParams, variant_name
from roughnav.sim.robots import Husky, IcrKinematicModel, estimate_icr_parameters
from roughnav.sim.world import World

# -- the test table ------------------------------------------------------------------------


METRICS = ("success", "collision", "timeout", "time_s", "path_m", "near_goal_s",
           "near_goal_excess_s")  # fmt: skip


def aggregate(per_seed: pd.DataFrame, by: tuple[str, ...] = ("variant", "world")) -> pd.DataFrame:
    """IQM over seeds with a 95 % stratified-bootstrap CI for every metric."""
    return aggregate_seeds(per_seed, METRICS, by, count=("episodes_per_seed", "episodes"))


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
    test success and collision rate in every environment, its Table I numbers, and its binned
    Q statistics (``timestep`` rows)."""
    rows: list[dict[str, Any]] = []
    for r in per_seed.to_dict("records"):
        base = {"variant": r["variant"], "seed": int(r["seed"]), "world": r["world"]}
        rows.append({"metric": "test_success", "value": float(r["success"]), **base})
        rows.append({"metric": "test_collision", "value": float(r["collision"]), **base})
    for r in table1_runs.to_dict("records"):
        base = {"variant": variant_name(r["world"], "husky"), "seed": int(r["seed"]),
                "world": r["world"]}  # fmt: skip
        for metric in ("wall_h", "q_max", "q_avg", "loss", "converged"):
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
