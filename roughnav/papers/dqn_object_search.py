"""Lee & Yusuf, "Mobile Robot Navigation Using Deep Reinforcement Learning" (Processes 2022).

DQN against Double DQN on a target-object search: config, training, evaluation and the
tables and figures of the notebook ``notebooks/dqn_object_search.py``. Sources cited in the
fields: "Sec." / "Table" / "Fig." / "eq." are the paper (papers/dqn_object_search.yaml);
"SB2" is the DQN class of Stable Baselines 2, whose defaults the paper says it kept; "ROBOTIS"
is the TurtleBot3 machine-learning package whose stage reward the paper uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from roughnav.config import PaperConfig, ParameterError, device_param, param

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path

    import numpy as np
    import pandas as pd

PAPER_ID = "dqn_object_search"
AGENTS = ("dqn", "ddqn")
"""``dqn``: SB3's DQN target (max over the target network); ``ddqn``: Double DQN (eq. 3)."""
ENV_ID = "roughnav/ObjectSearch-v0"


@dataclass(frozen=True)
class DqnObjectSearchConfig(PaperConfig):
    """DQN vs Double DQN searching for and reaching a target object (Lee & Yusuf 2022)."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds, each training both agents",
        "unstated in the paper (one run per agent); five as rliable recommends",
        budget=True,
    )
    total_steps: int = param(150_000, "training steps per agent", "Table 2", budget=True)
    gamma: float = param(0.99, "discount factor", "Table 2; Figs. 14/17 sweep it")
    learning_rate: float = param(5e-4, "Adam learning rate", "Table 2")
    buffer_size: int = param(1_000_000, "replay buffer capacity", "Table 2")
    batch_size: int = param(64, "minibatch size", "Table 2")
    exploration_initial_eps: float = param(1.0, "initial epsilon", "Table 2")
    exploration_final_eps: float = param(0.02, "final epsilon", "Table 2")
    exploration_fraction: float = param(
        0.1,
        "share of training over which epsilon anneals linearly",
        "Table 2 'epsilon annealing factor 0.1', read as SB2's exploration_fraction",
    )
    target_update_interval: int = param(500, "steps between target-network copies", "Table 2")
    net_arch: tuple[int, ...] = param(
        (64, 64), "hidden layers of the Q-network", "Sec. 3.6: SB2's default MLP, 2 x 64"
    )
    learning_starts: int = param(1000, "random-policy steps before learning", "SB2 default")
    train_freq: int = param(1, "environment steps per gradient step", "SB2 default")
    detector_noise: float = param(
        0.05,
        "std of the geometric detector's confidence noise",
        "unstated (the paper's SSD detector has its own errors); our choice",
    )
    evaluations: int = param(5, "independent test runs per agent", "Sec. 4, Table 3")
    eval_episodes: int = param(
        100, "episodes per test run", "Sec. 4: 100 test episodes", budget=True
    )
    detector_views: int = param(
        300,
        "random camera views on which the pixel and geometric detectors are compared",
        "issue: a few hundred views",
        budget=True,
    )
    device: str = device_param()

    PROFILES: ClassVar = {
        "smoke": {
            "seeds": (0,),
            "total_steps": 1500,
            "eval_episodes": 5,
            "detector_views": 20,
        },
        "quick": {"seeds": (0, 1), "total_steps": 60_000},
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "goals_ddqn"

    def validate(self) -> None:
        super().validate()
        if not 0.0 < self.gamma < 1.0:
            raise ParameterError("gamma", f"must be in (0, 1), got {self.gamma}")
        if not 0.0 < self.exploration_fraction <= 1.0:
            raise ParameterError("exploration_fraction", "must be in (0, 1]")
        if not 0.0 <= self.exploration_final_eps <= self.exploration_initial_eps <= 1.0:
            raise ParameterError(
                "exploration_final_eps", "need 0 <= final <= initial <= 1 (epsilon)"
            )
        if self.evaluations < 2:
            raise ParameterError("evaluations", "need at least 2 for a sample std")


# -- training -----------------------------------------------------------------------------------


def run_specs(config: DqnObjectSearchConfig, root: Path) -> list[Any]:
    """One training run per (agent, seed)."""
    from roughnav.experiment import RunSpec

    common = {
        "total_steps": config.total_steps,
        "gamma": config.gamma,
        "learning_rate": config.learning_rate,
        "buffer_size": config.buffer_size,
        "batch_size": config.batch_size,
        "exploration_initial_eps": config.exploration_initial_eps,
        "exploration_final_eps": config.exploration_final_eps,
        "exploration_fraction": config.exploration_fraction,
        "target_update_interval": config.target_update_interval,
        "net_arch": list(config.net_arch),
        "learning_starts": config.learning_starts,
        "train_freq": config.train_freq,
        "detector_noise": config.detector_noise,
        "device": config.device,
    }
    return [
        RunSpec(agent, seed, {**common, "agent": agent}, root, f"{__name__}:train")
        for agent in AGENTS
        for seed in config.seeds
    ]


def make_env(detector_noise: float, detector: str = "geometric") -> Any:
    """The search env with the 100-step limit; ``detector`` geometric or pixel."""
    import functools

    import gymnasium as gym

    import roughnav  # noqa: F401  (registers the envs)
    from roughnav.envs.object_search import CAMERA_MOUNT
    from roughnav.sim.sensors import ColourDetector, GeometricDetector

    if detector == "geometric":
        factory = functools.partial(GeometricDetector, mount=CAMERA_MOUNT, noise_std=detector_noise)
    elif detector == "pixel":
        factory = functools.partial(ColourDetector, mount=CAMERA_MOUNT)
    else:
        raise ValueError(f"detector: unknown {detector!r}; allowed: geometric, pixel")
    return gym.make(ENV_ID, detector=factory)


def agent_class(agent: str) -> type:
    from roughnav.agents.dqn import DoubleDQN, TdLoggingDQN

    if agent not in AGENTS:
        raise ParameterError("agent", f"unknown {agent!r}; allowed: {', '.join(AGENTS)}")
    return DoubleDQN if agent == "ddqn" else TdLoggingDQN


def train(spec: Any, out_dir: Path, progress: Callable[[int], None]) -> dict[str, Any]:
    """Train one agent for ``total_steps``; save the model and the per-episode log."""
    import numpy as np
    import pandas as pd
    from stable_baselines3.common.callbacks import BaseCallback

    from roughnav.devices import resolve_device

    p = spec.params
    env = make_env(p["detector_noise"])
    model = agent_class(p["agent"])(
        "MlpPolicy",
        env,
        learning_rate=p["learning_rate"],
        # the buffer never holds more than the run's steps; a larger one changes nothing
        buffer_size=min(p["buffer_size"], p["total_steps"]),
        learning_starts=p["learning_starts"],
        batch_size=p["batch_size"],
        gamma=p["gamma"],
        train_freq=p["train_freq"],
        gradient_steps=1,
        target_update_interval=p["target_update_interval"],
        exploration_fraction=p["exploration_fraction"],
        exploration_initial_eps=p["exploration_initial_eps"],
        exploration_final_eps=p["exploration_final_eps"],
        policy_kwargs={"net_arch": list(p["net_arch"])},
        seed=spec.seed,
        device=resolve_device(p["device"]),
    )
    rows: list[dict[str, Any]] = []

    class EpisodeLog(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.ret, self.reported, self.td_seen, self.detections = 0.0, 0, 0, 0

        def _on_step(self) -> bool:
            info, done = self.locals["infos"][0], self.locals["dones"][0]
            self.ret += float(self.locals["rewards"][0])
            self.detections += info["event"] == "assumed"
            if done:
                td = model.td_errors[self.td_seen :]
                self.td_seen = len(model.td_errors)
                rows.append(
                    {
                        "timestep": self.num_timesteps,
                        "return": self.ret,
                        "length": info["episode"]["l"] if "episode" in info else 0,
                        "goals": info["goals_reached"],
                        "collision": bool(info["collision"]),
                        "detections": self.detections,
                        "td_error": float(np.mean(td)) if td else float("nan"),
                        "epsilon": model.exploration_rate,
                    }
                )
                self.ret, self.detections = 0.0, 0
            if self.num_timesteps - self.reported >= 500:
                progress(self.num_timesteps - self.reported)
                self.reported = self.num_timesteps
            return True

    log = EpisodeLog()
    model.learn(int(p["total_steps"]), callback=log)
    progress(model.num_timesteps - log.reported)
    env.close()
    model.save(out_dir / "model.zip")
    episodes = pd.DataFrame(rows, columns=["timestep", "return", "length", "goals", "collision",
                                           "detections", "td_error", "epsilon"])  # fmt: skip
    episodes.to_csv(out_dir / "episodes.csv", index=False)
    last = episodes.tail(100)
    return {
        "episodes": len(episodes),
        "device": str(model.device),
        "final_goals_per_episode": float(last["goals"].mean()) if len(last) else 0.0,
    }


PAPER_TRAINING_HOURS = 15.0
"""Sec. 4: training 150,000 steps "took around 15 h" (one agent; i7-9750H + GTX 1650)."""


def training_cost(records: list[dict[str, Any]], total_steps: int) -> pd.DataFrame:
    """Per run: wall time, steps/s and device; then the mean per agent beside the paper's
    ~15 h for 150,000 steps (scaled to this run's steps)."""
    import pandas as pd

    rows = [
        {
            "agent": r["variant"],
            "seed": r["seed"],
            "steps": total_steps,
            "wall_s": r["wall_seconds"],
            "steps_per_s": total_steps / r["wall_seconds"],
            "device": r["summary"]["device"],
            "episodes": r["summary"]["episodes"],
        }
        for r in records
    ]
    table = pd.DataFrame(rows)
    paper_s = PAPER_TRAINING_HOURS * 3600.0 * total_steps / 150_000
    table["paper_wall_s (15 h / 150k steps, scaled)"] = paper_s
    return table


def training_curves(episodes: pd.DataFrame, window: int = 100) -> pd.DataFrame:
    """Per (variant, seed): the running mean over ``window`` episodes of the return and of the
    TD error, against the step at each episode's end — the paper's "average cumulative reward
    (TD error) over 100" of Figs. 12, 13, 15, 16."""
    frames = []
    for (_variant, _seed), g in episodes.groupby(["variant", "seed"], sort=False):
        g = g.sort_values("timestep")
        frames.append(
            g.assign(
                avg_return=g["return"].rolling(window, min_periods=1).mean(),
                avg_td_error=g["td_error"].rolling(window, min_periods=1).mean(),
                avg_goals=g["goals"].rolling(window, min_periods=1).mean(),
            )[["variant", "seed", "timestep", "avg_return", "avg_td_error", "avg_goals"]]
        )
    import pandas as pd

    return pd.concat(frames, ignore_index=True)


def bin_curves(curves: pd.DataFrame, total_steps: int, bins: int = 40) -> pd.DataFrame:
    """The running means of :func:`training_curves` averaged into ``bins`` equal step bins
    (labelled by their right edge), so that seeds line up for a mean and band."""
    import numpy as np

    edges = np.linspace(0, total_steps, bins + 1)[1:]
    label = edges[np.searchsorted(edges, curves["timestep"]).clip(0, bins - 1)]
    return (
        curves.assign(timestep=label)
        .groupby(["variant", "seed", "timestep"], as_index=False)
        .mean()
    )


def plot_training(binned: pd.DataFrame) -> Any:
    """Figs. 12/15 and 13/16 analogues: average reward, average TD error and cans reached per
    training episode against steps, DQN beside DDQN (mean and min-max band over seeds)."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import mean_band

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for agent, label in (("dqn", "DQN"), ("ddqn", "Double DQN")):
        part = binned[binned["variant"] == agent]
        mean_band(axes[0], part, "timestep", "avg_return", label=label)
        mean_band(axes[1], part, "timestep", "avg_td_error", label=label)
        mean_band(axes[2], part, "timestep", "avg_goals", label=label)
    axes[0].set(ylabel="average cumulative reward", title="Figs. 12 / 15 analogue: reward")
    axes[1].set(ylabel="average |TD error|", title="Figs. 13 / 16 analogue: TD error")
    axes[2].set(ylabel="cans reached per episode", title="training episodes: cans reached")
    for ax in axes:
        ax.set_xlabel("training step")
    axes[0].legend()
    return fig


# -- evaluation ---------------------------------------------------------------------------------


def load_model(path: Path, agent: str) -> Any:
    return agent_class(agent).load(path, device="cpu")


def greedy_policy(model: Any) -> Callable[[np.ndarray], int]:
    """argmax_a Q(s, a) of a trained model as a plain function (no exploration)."""
    import torch as th

    q_net = model.q_net
    q_net.set_training_mode(False)

    def act(obs: np.ndarray) -> int:
        with th.no_grad():
            q = q_net(th.as_tensor(obs, dtype=th.float32).unsqueeze(0))
        return int(q.argmax(dim=1).item())

    return act


def run_episodes(
    policy: Callable[[np.ndarray], int], env: Any, episodes: int, seed: int
) -> pd.DataFrame:
    """``episodes`` test episodes (the first reset seeded): one row per episode with its goals,
    how it ended, detections and discarded goals."""
    import pandas as pd

    rows = []
    obs, _ = env.reset(seed=seed)
    for k in range(episodes):
        if k:
            obs, _ = env.reset()
        ret, steps, assumed, discarded = 0.0, 0, 0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            ret += reward
            steps += 1
            assumed += info["event"] == "assumed"
            discarded += info["event"] == "discarded"
            if terminated or truncated:
                break
        rows.append(
            {
                "episode": k,
                "goals": info["goals_reached"],
                "collision": bool(info["collision"]),
                "steps": steps,
                "return": ret,
                "assumed": assumed,
                "discarded": discarded,
            }
        )
    return pd.DataFrame(rows)


def evaluate(
    model_path: Path,
    agent: str,
    evaluations: int,
    episodes: int,
    seed: int,
    detector_noise: float = 0.05,
) -> pd.DataFrame:
    """Table 3 protocol: ``evaluations`` independent test runs of ``episodes`` episodes each.

    One row per test run: goals reached (the paper's count), collisions, time-outs, detections
    and discarded goals. Run ``e`` uses evaluation seed ``seed + e``.
    """
    import pandas as pd

    env = make_env(detector_noise)
    try:
        policy = greedy_policy(load_model(model_path, agent))
        rows = []
        for e in range(evaluations):
            ep = run_episodes(policy, env, episodes, seed + e)
            rows.append(
                {
                    "evaluation": e + 1,
                    "goals": int(ep["goals"].sum()),
                    "collisions": int(ep["collision"].sum()),
                    "timeouts": int((~ep["collision"]).sum()),
                    "episodes": len(ep),
                    "assumed": int(ep["assumed"].sum()),
                    "discarded": int(ep["discarded"].sum()),
                }
            )
    finally:
        env.close()
    return pd.DataFrame(rows)


def _evaluate_spec(job: tuple[Any, int, int, float]) -> pd.DataFrame:
    spec, evaluations, episodes, noise = job
    table = evaluate(
        spec.run_dir / "model.zip", spec.variant, evaluations, episodes,
        100_000 + 1000 * spec.seed, noise,
    )  # fmt: skip
    return table.assign(variant=spec.variant, seed=spec.seed)


def evaluate_runs(config: DqnObjectSearchConfig, specs: list[Any]) -> pd.DataFrame:
    """Every trained agent through the Table 3 protocol, two agents at a time.

    Evaluation seeds (100,000 + 1000 x training seed + test run) are disjoint from training.
    """
    import pandas as pd

    from roughnav.experiment import parallel_map

    jobs = [(s, config.evaluations, config.eval_episodes, config.detector_noise) for s in specs]
    tables = parallel_map(_evaluate_spec, jobs, desc="evaluating")
    return pd.concat(tables, ignore_index=True)


def table3(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per (agent, seed): mean, sample std and max goals over the test runs (Table 3)."""
    g = per_run.groupby(["variant", "seed"], sort=False)["goals"]
    out = g.agg(mean="mean", std=lambda x: x.std(ddof=1), max="max").reset_index()
    cols = per_run.groupby(["variant", "seed"], sort=False)[["collisions", "episodes"]].sum()
    out["collision_rate"] = (cols["collisions"] / cols["episodes"]).to_numpy()
    return out


PAPER_TABLE3 = {"dqn": (150.0, 11.22, 163.0), "ddqn": (158.0, 10.88, 171.0)}
"""Table 3: mean, sample std and max goals over five tests of 100 episodes."""


def table3_summary(per_seed: pd.DataFrame) -> pd.DataFrame:
    """Table 3 beside ours: per agent, each statistic's IQM over seeds with its 95 % CI."""
    import pandas as pd

    from roughnav.evaluation import interval_estimate

    rows = []
    for agent in AGENTS:
        g = per_seed[per_seed["variant"] == agent]
        for i, stat in enumerate(("mean", "std", "max")):
            est = interval_estimate(g[stat].to_numpy(), metric="iqm")
            rows.append(
                {
                    "agent": agent.upper(),
                    "statistic": stat,
                    "paper": PAPER_TABLE3[agent][i],
                    "ours (IQM over seeds)": est.value,
                    "95% CI": f"[{est.low:.3g}, {est.high:.3g}]",
                    "seeds": est.n_runs,
                }
            )
    return pd.DataFrame(rows)


def ddqn_gain(per_seed: pd.DataFrame) -> dict[str, float]:
    """DDQN minus DQN mean goals, absolute and relative to DQN, with 95 % bootstrap CIs
    (seeds resampled within each agent)."""
    import numpy as np

    from roughnav.evaluation import Estimate, difference_estimate

    dqn = per_seed.loc[per_seed["variant"] == "dqn", "mean"].to_numpy()
    ddqn = per_seed.loc[per_seed["variant"] == "ddqn", "mean"].to_numpy()
    diff = difference_estimate(ddqn, dqn)
    nan = float("nan")
    rel = (
        difference_estimate(ddqn, dqn, relative=True)
        if np.all(dqn > 0)  # relative to zero goals is undefined
        else Estimate(nan, nan, nan, diff.n_runs)
    )
    return {
        "diff": diff.value,
        "diff_low": diff.low,
        "diff_high": diff.high,
        "relative": rel.value,
        "relative_low": rel.low,
        "relative_high": rel.high,
        "seeds": min(len(dqn), len(ddqn)),
    }


def evaluate_cli(
    profile: str, env: str, episodes: int, seed: int, agent: str | None = None
) -> dict[str, Any]:
    """``roughnav evaluate dqn_object_search``: every saved seed of ``agent`` (default ddqn)
    over the profile's test runs (five) of ``episodes`` episodes each, on the search arena
    (``--env search``), from evaluation seed ``seed``."""
    from roughnav.paths import RESULTS_DIR

    variant = agent or "ddqn"
    if variant not in AGENTS:
        raise ParameterError("agent", f"unknown {variant!r}; allowed: {', '.join(AGENTS)}")
    if env != "search":
        raise ParameterError("env", f"unknown {env!r}; allowed: search")
    config = DqnObjectSearchConfig().for_profile(profile)
    folder = RESULTS_DIR / PAPER_ID / profile / "agents" / variant
    models = sorted(folder.glob("seed*/model.zip"))
    if not models:
        raise ParameterError("profile", f"no saved agents in {folder}; run the notebook first")
    per_seed = {}
    for m in models:
        table = evaluate(m, variant, config.evaluations, episodes, seed, config.detector_noise)
        per_seed[m.parent.name] = {
            "goals_mean": float(table["goals"].mean()),
            "goals_std": float(table["goals"].std(ddof=1)),
            "goals_max": int(table["goals"].max()),
            "collision_rate": float(table["collisions"].sum() / table["episodes"].sum()),
        }
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "episodes_per_run": episodes, "runs": config.evaluations, "seed": seed,
            "per_seed": per_seed}  # fmt: skip


# -- one search, step by step (Fig. 10) -------------------------------------------------------


def search_trace(model_path: Path, agent: str, seed: int, max_episodes: int = 20) -> pd.DataFrame:
    """One test episode that searches, detects and then reaches the can, step by step: pose,
    confidence, assumed goal and events — the first of ``max_episodes`` seeded episodes in
    which a goal is assumed before the arrival, else the last one tried."""
    import pandas as pd

    env = make_env(0.05)
    policy = greedy_policy(load_model(model_path, agent))
    obs, info = env.reset(seed=seed)
    rows: list[dict[str, Any]] = []
    for _ in range(max_episodes):
        rows = [_trace_row(0, info, "start")]
        for t in range(1, 101):
            obs, _, terminated, truncated, info = env.step(policy(obs))
            rows.append(_trace_row(t, info, "reached" if info["is_success"] else info["event"]))
            if info["is_success"] or terminated or truncated:
                break
        if info["is_success"] and any(r["goal_x"] == r["goal_x"] for r in rows[:-1]):
            break  # reached, and a goal was assumed on the way (goal_x is not NaN)
        obs, info = env.reset()
    env.close()
    return pd.DataFrame(rows)


def _trace_row(t: int, info: dict[str, Any], event: str) -> dict[str, Any]:
    """One step of a search trace; ``start`` rows mark a reset (also one seeing the can)."""
    x, y, yaw = info["pose"]
    goal = info["assumed_goal"]
    return {
        "t": t,
        "x": x,
        "y": y,
        "yaw": yaw,
        "confidence": info["confidence"],
        "goal_x": goal[0] if goal else math.nan,
        "goal_y": goal[1] if goal else math.nan,
        "target_x": info["target"][0],
        "target_y": info["target"][1],
        "event": event,
    }


def plot_search(trace: pd.DataFrame, layout: Any, dt: float, agent: str = "ddqn") -> Any:
    """Fig. 10 analogue: the path of one search coloured by phase (exploring, driving to the
    assumed goal), the detection point, the assumed goal and the can; beside it the detector's
    confidence over time with the 0.70 and 0.85 thresholds."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import draw_layout

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1.1, 1]})
    draw_layout(ax, layout)
    assumed = trace["goal_x"].notna()
    ax.plot(trace["x"], trace["y"], color="0.6", lw=1, zorder=1)
    ax.scatter(trace["x"][~assumed], trace["y"][~assumed], s=9, color="tab:blue", label="exploring")
    ax.scatter(trace["x"][assumed], trace["y"][assumed], s=9, color="tab:orange",
               label="to the assumed goal")  # fmt: skip
    first = trace.index[trace["goal_x"].notna()]  # the first step with an assumed goal
    if len(first):
        row = trace.loc[first[0]]
        ax.plot(row["x"], row["y"], marker="D", color="tab:red", ms=7, ls="", label="detection")
        ax.plot(row["goal_x"], row["goal_y"], marker="x", color="tab:red", ms=9, ls="",
                label="assumed goal")  # fmt: skip
    ax.plot(trace["target_x"].iloc[0], trace["target_y"].iloc[0], marker="o", color="darkred",
            ms=8, ls="", label="can")  # fmt: skip
    ax.plot(trace["x"].iloc[0], trace["y"].iloc[0], marker="s", color="k", ms=6, ls="",
            label="start")  # fmt: skip
    ax.legend(fontsize=7, loc="lower left")
    outcome = "reached" if (trace["event"] == "reached").any() else "not reached"
    ax.set_title(
        f"Fig. 10 analogue: one {agent.upper()} search ({outcome}, {len(trace) - 1} steps)"
    )
    ax2.plot(trace["t"] * dt, trace["confidence"], color="tab:purple")
    for level, text, style in ((0.70, "assume a goal", "--"), (0.85, "confirm it", ":")):
        ax2.axhline(level, color="0.5", ls=style, lw=1)
        ax2.text(0, level + 0.01, text, fontsize=7, color="0.4")
    ax2.set(xlabel="time (s)", ylabel="detector confidence", ylim=(0, 1.02),
            title="detector confidence along the search")  # fmt: skip
    return fig


# -- the two detectors --------------------------------------------------------------------------


def detector_agreement(views: int, seed: int) -> pd.DataFrame:
    """Random robot poses in the search arena, each seen by both detectors.

    One row per view: the true distance and bearing of the can from the robot, whether each
    detector reports it, their confidences, and each one's position error (m) against the
    can's true position.
    """
    import numpy as np
    import pandas as pd

    from roughnav.envs.object_search import CAMERA_MOUNT
    from roughnav.sim.sensors import ColourDetector, GeometricDetector

    env = make_env(0.0).unwrapped
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    geometric = GeometricDetector(mount=CAMERA_MOUNT)
    pixel = ColourDetector(mount=CAMERA_MOUNT)
    rows = []
    while len(rows) < views:
        tx, ty = env.target
        # stand 0.6-4 m from the can, facing it within +-60 degrees, so most views can see it
        r, a = rng.uniform(0.6, 4.0), rng.uniform(-math.pi, math.pi)
        x, y = tx + r * math.cos(a), ty + r * math.sin(a)
        if not env.arena.is_free(x, y, env.robot.radius + 0.05):
            continue
        yaw = math.atan2(ty - y, tx - x) + rng.uniform(-math.pi / 3, math.pi / 3)
        env.robot.reset(x, y, yaw)
        row: dict[str, Any] = {"distance": r, "bearing": math.atan2(
            math.sin(math.atan2(ty - y, tx - x) - yaw), math.cos(math.atan2(ty - y, tx - x) - yaw)
        )}  # fmt: skip
        for name, det in (("geometric", geometric), ("pixel", pixel)):
            d = det.detect(env.robot, env.target_id)
            row[f"{name}_seen"] = d.position is not None
            row[f"{name}_confidence"] = d.confidence
            if d.position is None:
                row[f"{name}_error_m"] = math.nan
            else:
                c, s = math.cos(yaw), math.sin(yaw)
                wx = x + c * d.position[0] - s * d.position[1]
                wy = y + s * d.position[0] + c * d.position[1]
                row[f"{name}_error_m"] = math.hypot(wx - tx, wy - ty)
        rows.append(row)
        if len(rows) % 25 == 0:  # move the can now and then, for varied backgrounds
            env.place((x, y, yaw), env.arena.sample_free(rng, 0.3))
    env.close()
    return pd.DataFrame(rows)


def plot_agreement(views: pd.DataFrame) -> Any:
    """Detection rate by distance and confidence against distance, for both detectors."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    bins = np.linspace(0.5, 4.0, 8)
    mid = 0.5 * (bins[1:] + bins[:-1])
    idx = np.digitize(views["distance"], bins) - 1
    for name in ("geometric", "pixel"):
        rate = [views[f"{name}_seen"][idx == i].mean() for i in range(len(mid))]
        axes[0].plot(mid, rate, marker="o", label=name)
        seen = views[views[f"{name}_seen"]]
        axes[1].scatter(seen["distance"], seen[f"{name}_confidence"], s=8, label=name, alpha=0.7)
    axes[0].set(xlabel="distance to the can (m)", ylabel="detection rate", ylim=(0, 1.05),
                title="detection rate by distance")  # fmt: skip
    axes[1].axhline(0.70, color="0.5", ls="--", lw=1)
    axes[1].set(xlabel="distance to the can (m)", ylabel="confidence", title="confidence")
    axes[0].legend()
    return fig


def agreement_summary(views: pd.DataFrame) -> pd.DataFrame:
    """Detection rates, agreement and position errors of the two detectors."""
    import pandas as pd

    both = views["geometric_seen"] & views["pixel_seen"]
    assumed = (views["geometric_confidence"] >= 0.7) == (views["pixel_confidence"] >= 0.7)
    rows = [
        ("views", len(views)),
        ("geometric detection rate", views["geometric_seen"].mean()),
        ("pixel detection rate", views["pixel_seen"].mean()),
        ("seen by both or neither", (views["geometric_seen"] == views["pixel_seen"]).mean()),
        ("same side of the 0.70 threshold", assumed.mean()),
        ("pixel position error, median (m)", views.loc[both, "pixel_error_m"].median()),
        ("pixel position error, 90th pct (m)", views.loc[both, "pixel_error_m"].quantile(0.9)),
        (
            "confidence difference, median |geo - pixel|",
            (views.loc[both, "geometric_confidence"] - views.loc[both, "pixel_confidence"])
            .abs()
            .median(),
        ),
    ]
    return pd.DataFrame(rows, columns=["quantity", "value"])


# -- the discount-factor sweep (Figs. 14, 17) ---------------------------------------------------


def sweep_rows(per_seed: pd.DataFrame, binned: pd.DataFrame) -> list[dict[str, Any]]:
    """What a sweep point reports (``metrics.json`` ``sweep_metrics``): per agent and seed the
    test goals and the final average training return, and the binned training curve."""
    rows: list[dict[str, Any]] = []
    for r in per_seed.to_dict("records"):
        base = {"agent": r["variant"], "seed": int(r["seed"])}
        rows.append({"metric": "test_goals_mean", "value": float(r["mean"]), **base})
    for (agent, seed), g in binned.groupby(["variant", "seed"], sort=False):
        base = {"agent": agent, "seed": int(seed)}
        g = g.sort_values("timestep")
        rows.append({"metric": "final_avg_return", "value": float(g["avg_return"].iloc[-1]),
                     **base})  # fmt: skip
        rows.extend(
            {"metric": "avg_return", "value": float(v), "timestep": int(t), **base}
            for t, v in zip(g["timestep"], g["avg_return"], strict=True)
        )
    return rows


def gamma_table(merged: pd.DataFrame) -> pd.DataFrame:
    """Per agent and gamma: final average training return and test goals, IQM over seeds with
    the 95 % CI's ends (``<metric>_low``, ``<metric>_high``)."""
    import pandas as pd

    from roughnav.evaluation import interval_estimate

    rows = []
    scalar = merged[merged["metric"].isin(["final_avg_return", "test_goals_mean"])]
    for (agent, gamma), g in scalar.groupby(["agent", "gamma"], sort=True):
        row: dict[str, Any] = {"agent": agent, "gamma": gamma}
        for metric in ("final_avg_return", "test_goals_mean"):
            est = interval_estimate(g.loc[g["metric"] == metric, "value"].to_numpy())
            row[metric] = est.value
            row[f"{metric}_low"], row[f"{metric}_high"] = est.low, est.high
            row["seeds"] = est.n_runs
        rows.append(row)
    return pd.DataFrame(rows)


def best_gamma(table: pd.DataFrame) -> dict[str, tuple[float, bool]]:
    """Per agent: the gamma with the highest final average training return (the paper's
    criterion in Figs. 14 and 17), and whether it is clearly best — its CI's lower end above
    every other gamma's upper end."""
    out = {}
    for agent, g in table.groupby("agent", sort=False):
        best = g["final_avg_return"].idxmax()
        others = g["final_avg_return_high"].drop(best)
        clear = bool(g.loc[best, "final_avg_return_low"] > others.max()) if len(others) else False
        out[agent] = (float(g.loc[best, "gamma"]), clear)
    return out


def plot_gamma_sweep(merged: pd.DataFrame) -> Any:
    """Figs. 14 / 17 analogue: average cumulative reward against steps for each gamma, one
    panel per agent (mean and min-max band over seeds), and the test goals against gamma."""
    import matplotlib.pyplot as plt

    from roughnav.evaluation import interval_estimate
    from roughnav.plotting import mean_band

    curves = merged[merged["metric"] == "avg_return"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
    for ax, agent, number in zip(axes[:2], AGENTS, ("14", "17"), strict=True):
        part = curves[curves["agent"] == agent]
        for gamma, g in part.groupby("gamma", sort=True):
            mean_band(ax, g, "timestep", "value", label=f"γ = {gamma}")
        ax.set(xlabel="training step", ylabel="average cumulative reward",
               title=f"Fig. {number} analogue: {agent.upper()}")  # fmt: skip
        ax.legend(fontsize=8)
    goals = merged[merged["metric"] == "test_goals_mean"]
    for agent, g in goals.groupby("agent", sort=False):
        xs, ys, lo, hi = [], [], [], []
        for gamma, gg in g.groupby("gamma", sort=True):
            est = interval_estimate(gg["value"].to_numpy())
            xs.append(gamma)
            ys.append(est.value)
            lo.append(est.value - est.low)
            hi.append(est.high - est.value)
        axes[2].errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=agent.upper())
    axes[2].set(xlabel="discount factor γ", ylabel="goals per test run (IQM, 95 % CI)",
                title="test goals by discount factor")  # fmt: skip
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    return fig


def sweep_figures(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The sweep plotter of this paper (``roughnav sweep dqn_object_search``)."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import save_figure, use_style

    if "gamma" not in merged.columns:
        return []
    use_style()
    fig = plot_gamma_sweep(merged)
    path = save_figure(fig, out_dir, "fig14_17_gamma_sweep")
    plt.close(fig)
    return [path]
