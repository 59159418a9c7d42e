"""``make bench``: env steps/s against the floor of the PyBullet calls a step cannot avoid.

For every registered env this measures, with seeded random actions:

- ``env``: ``step()`` calls per second in one process (resets excluded from the clock and
  counted separately);
- ``env_2proc``: the total of two processes stepping their own env at once;
- ``floor``: the primitive calls one step makes, timed alone on the same scene — the physics
  substeps, the lidar's ``rayTestBatch``, the camera frame (ray march over the height array),
  the elevation-map read — and their sum as a steps/s ceiling.

``overhead = floor steps/s / env steps/s`` is what the Python around the primitives costs; the
design target is at most 1.5. Results go to ``results/bench/bench.csv``, a plot beside it and
a ``run.json``.
"""

from __future__ import annotations

import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from roughnav.envs import register_envs
from roughnav.envs.timing import time_env_steps
from roughnav.paths import RESULTS_DIR
from roughnav.plotting import save_figure, use_style
from roughnav.records import build_record, now, write_json_atomic

TARGETS = {
    "roughnav/FlatLidarNav-v0": 3000.0,
    "roughnav/HuskyLidarNav-v0": 1000.0,
    "roughnav/ObjectSearch-v0": 3000.0,
    "roughnav/RoughTerrainNav-v0": 300.0,
    "roughnav/SkidSteerNav-v0": 500.0,
}
"""Steps/s targets on a 2-core CPU, one process (issue: simulation core)."""


def _worker(args: tuple[str, int, int]) -> float:
    env_id, steps, seed = args
    return time_env_steps(env_id, steps, seed, floor=False)["steps_per_s"]


def time_two_processes(env_id: str, steps: int) -> float:
    """Total steps/s of two processes each stepping its own env at the same time."""
    with mp.get_context("spawn").Pool(2) as pool:
        rates = pool.map(_worker, [(env_id, steps, 1), (env_id, steps, 2)])
    return float(sum(rates))


def run(
    steps: int = 3000, out_dir: Path = RESULTS_DIR / "bench", env_ids: list[str] | None = None
) -> Any:
    """Benchmark every env (or ``env_ids``) and write the table, plot and run record."""
    started, t0 = now(), time.perf_counter()
    rows = []
    for env_id in env_ids or register_envs():
        n = max(steps // 10, 100) if "Rough" in env_id or "OffRoad" in env_id else steps
        single = time_env_steps(env_id, n)
        two = time_two_processes(env_id, n)
        floor = single["floor_us"]
        floor_us = sum(floor.values())
        rows.append(
            {
                "env": env_id,
                "env_steps_per_s": single["steps_per_s"],
                "env_2proc_steps_per_s": two,
                "floor_steps_per_s": 1e6 / floor_us,
                "overhead": (1e6 / floor_us) / single["steps_per_s"],
                "target_steps_per_s": TARGETS.get(env_id, float("nan")),
                "meets_target": single["steps_per_s"] >= TARGETS.get(env_id, 0.0),
                "reset_ms": single["reset_ms"],
                **{f"floor_{k}_us": v for k, v in floor.items()},
                "steps_timed": n,
            }
        )
        print(
            f"{env_id}: {single['steps_per_s']:.0f} steps/s (2 procs {two:.0f}), floor "
            f"{1e6 / floor_us:.0f} steps/s, overhead {rows[-1]['overhead']:.2f}x, "
            f"reset {single['reset_ms']:.1f} ms; floor parts (us): "
            + ", ".join(f"{k} {v:.0f}" for k, v in floor.items())
        )
    table = pd.DataFrame(rows)
    out_dir.mkdir(parents=True, exist_ok=True)
    table.to_csv(out_dir / "bench.csv", index=False)
    (out_dir / "bench.md").write_text(
        table.round(2).to_markdown(index=False, floatfmt=".6g") + "\n"
    )

    use_style()
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    x = np.arange(len(table))
    width = 0.27
    ax.bar(x - width, table["env_steps_per_s"], width, label="env, 1 process")
    ax.bar(x, table["env_2proc_steps_per_s"], width, label="env, 2 processes")
    ax.bar(x + width, table["floor_steps_per_s"], width, label="floor (primitives alone)")
    ax.scatter(x - width, table["target_steps_per_s"], marker="_", s=400, c="k", label="target")
    ax.set_xticks(x, [e.split("/")[1] for e in table["env"]])
    ax.set_yscale("log")
    ax.set_ylabel("steps / s")
    ax.set_title("Env step rate against the floor of its PyBullet calls")
    ax.legend(fontsize=8)
    save_figure(fig, out_dir, "bench")
    plt.close(fig)
    record = build_record(
        paper_id="bench",
        profile="bench",
        parameters={"steps": steps, "envs": list(table["env"])},
        inputs_sha256="",
        started=started,
        finished=now(),
        wall_seconds=time.perf_counter() - t0,
        status="complete",
        headline=None,
        command=["roughnav", "bench", "--steps", str(steps)],
        device="cpu",  # PyBullet steps on the CPU; nothing here uses torch
    )
    write_json_atomic(out_dir / "run.json", record)
    return table
