"""The ``roughnav`` command: list, reproduce, sweep, and check the book's notebooks.

Bad parameters are reported in one line naming the parameter and the allowed values, with exit
code 2, before any work starts and before anything is written. A fault of the environment (a
results folder that cannot be written, a full disk, a folder another run is writing) is one
line too, with exit code 1.

Each command imports the modules it runs inside its own function: they bring torch, pandas,
matplotlib, papermill or pybullet, and only the command that needs them should pay for
loading them, so that ``roughnav --help`` and bad input answer in well under a second.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml
from tabulate import tabulate

from roughnav import registry
from roughnav.config import PROFILES, ParameterError
from roughnav.envs import register_envs
from roughnav.paths import RESULTS_DIR

if TYPE_CHECKING:
    import pandas as pd


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in text.replace(" ", "").split(",") if s != ""]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--seeds: expected comma-separated integers such as 0,1,2, got {text!r}"
        ) from None
    if not seeds:
        raise argparse.ArgumentTypeError("--seeds: expected at least one seed")
    return seeds


def _override(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"-p: expected name=value, got {text!r}")
    name, value = text.split("=", 1)
    return name.strip(), value


def parse_overrides(items: Sequence[tuple[str, str]]) -> dict[str, Any]:
    """``-p NAME=VALUE`` items as config overrides, each value read as YAML; a
    :class:`ParameterError` naming the parameter where a value is not YAML."""
    overrides = {}
    for name, text in items:
        try:
            overrides[name] = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or "not valid YAML"
            raise ParameterError(
                name or "-p", f"{text!r} is not a value ({problem}); e.g. 0.95, true, [1, 2]"
            ) from None
    return overrides


def _papers(text: str) -> list[str]:
    return [p for p in text.replace(",", " ").split() if p]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="roughnav", description="A reproducible workbook of deep-RL navigation papers."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    ls = sub.add_parser("list", help="the papers, their notebooks, profiles and results")
    ls.add_argument("--results-dir", type=Path, default=None, help="default: results/")

    rep = sub.add_parser("reproduce", help="execute notebooks headlessly with papermill")
    rep.add_argument(
        "--papers", type=_papers, default=None, help="paper ids (comma or space separated)"
    )
    rep.add_argument("--profile", default="quick", help=f"one of {', '.join(PROFILES)}")
    rep.add_argument("--seeds", type=_seeds, default=None, help="seed list such as 0,1,2")
    rep.add_argument(
        "-p",
        "--param",
        type=_override,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a config field (validated against the paper's config)",
    )
    rep.add_argument("--force", action="store_true", help="re-run even if up to date")
    rep.add_argument("--results-dir", type=Path, default=None, help="default: results/")
    rep.add_argument("--no-progress", action="store_true", help="no per-cell progress bar")

    sw = sub.add_parser(
        "sweep",
        help="run a notebook over a parameter grid (resumable), then merge the points",
        description="Execute PAPER's notebook once per point of a grid, skipping points that "
        "are complete and up to date, then merge the points' metrics into one table. Options "
        "not given come from the named sweep in the sweep file, if it has one.",
    )
    sw.add_argument("paper", help="paper id")
    sw.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=VALUES",
        help="NAME=a,b,c (YAML values) or NAME=0..9 (inclusive); repeat for a cartesian "
        "product; seed=... sets each point's training seed, other names are config fields",
    )
    sw.add_argument(
        "--name",
        default=None,
        help="a sweep of the sweep file, or the name of a --grid sweep (default: its parameter "
        "names joined by '-')",
    )
    sw.add_argument(
        "--file", type=Path, default=None, help="sweep file (default: notebooks/PAPER.sweeps.yaml)"
    )
    sw.add_argument(
        "--profile", default=None, help=f"one of {', '.join(PROFILES)} (default: file's, or quick)"
    )
    sw.add_argument("--backend", default=None, help="local (default) or ray")
    sw.add_argument("--address", default=None, help="Ray cluster HEAD:6379 (default: a local one)")
    sw.add_argument("--jobs", type=int, default=None, help="points at once (default: CPUs)")
    sw.add_argument(
        "--cpus-per-point",
        type=int,
        default=None,
        help="CPUs per point (default: CPUs / jobs; ray: 1)",
    )
    sw.add_argument(
        "--gpus-per-point", type=float, default=None, help="GPUs Ray reserves per point (0)"
    )
    sw.add_argument("--force", action="store_true", help="re-run points even if up to date")
    sw.add_argument("--merge-only", action="store_true", help="only merge the points there are")
    sw.add_argument("--results-dir", type=Path, default=None, help="default: results/")
    sw.add_argument("--no-progress", action="store_true", help="no live progress line")

    ev = sub.add_parser("evaluate", help="evaluate a paper's saved agents on fresh seeds")
    ev.add_argument("paper", help="paper id")
    ev.add_argument("--profile", default="quick", help=f"one of {', '.join(PROFILES)}")
    ev.add_argument("--env", default=None, help="evaluation world or env name")
    ev.add_argument(
        "--size",
        type=int,
        default=None,
        help="terrain area in m² (a3c_rough_terrain; with --traversability)",
    )
    ev.add_argument(
        "--traversability", type=float, default=None, help="traversable fraction (with --size)"
    )
    ev.add_argument("--episodes", type=int, default=100, help="episodes (or targets) per agent")
    ev.add_argument("--seed", type=int, default=12345, help="evaluation seed")
    ev.add_argument("--agent", default=None, help="which agent (paper-specific; default first)")
    ev.add_argument(
        "--waypoints", type=int, default=None, help="waypoints per run (hindsight_goal_conditioned)"
    )
    ev.add_argument("--json", action="store_true", help="print the metrics as JSON")

    bench = sub.add_parser("bench", help="env steps/s against the floor of their primitives")
    bench.add_argument("--steps", type=int, default=3000, help="steps timed per env (> 0)")
    bench.add_argument("--envs", nargs="*", default=None, help="env ids (default: all)")

    book = sub.add_parser(
        "book", help="build the static HTML book from results/ (and results/README.md)"
    )
    book.add_argument("--results-dir", type=Path, default=None, help="default: results/")
    book.add_argument("--out", type=Path, default=None, help="default: build/book/")
    book.add_argument("--index-only", action="store_true", help="only regenerate results/README.md")

    sub.add_parser("check-notebooks", help="fail if a notebook and its .py pair disagree")
    sub.add_parser("sync-notebooks", help="regenerate stripped .ipynb files from their .py pairs")
    return parser


def cmd_list(args: argparse.Namespace) -> int:
    from roughnav import runner  # heavy (papermill): see the module docstring

    rows = []
    for paper in registry.REGISTRY.values():
        states = []
        for profile in PROFILES:
            job = runner.plan(
                [paper.paper_id], profile, results_dir=args.results_dir or RESULTS_DIR
            )[0]
            states.append(f"{profile}: {runner.folder_status(job)}")
        rows.append(
            {
                "paper": paper.paper_id,
                "title": paper.title,
                "notebook": f"notebooks/{paper.notebook.name}",
                "results": ", ".join(states),
            }
        )
    print(tabulate(rows, headers="keys"))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from roughnav import runner  # heavy (papermill): see the module docstring

    overrides = parse_overrides(args.param)
    kwargs = {"results_dir": args.results_dir} if args.results_dir else {}
    jobs = runner.plan(args.papers, args.profile, args.seeds, overrides, **kwargs)
    outcomes = runner.reproduce(
        jobs, force=args.force, progress=not args.no_progress, command=sys.argv
    )
    print()
    print(tabulate(runner.summary_rows(outcomes), headers="keys"))
    from roughnav import book  # the registry and the verdict tables: see the module docstring

    index = book.write_index(args.results_dir or RESULTS_DIR)
    print(f"\nthe results at a glance: {runner.portable(index)}")
    return 1 if any(o.status == "failed" for o in outcomes) else 0


def cmd_book(args: argparse.Namespace) -> int:
    from roughnav import book  # nbconvert and mistune: see the module docstring

    results_dir = args.results_dir or RESULTS_DIR
    index = book.write_index(results_dir)
    print(f"wrote {index}")
    if not args.index_only:
        t0 = time.perf_counter()
        page = book.build(results_dir, args.out or book.BUILD_DIR)
        print(f"built the book in {time.perf_counter() - t0:.1f} s: open {page.as_uri()}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from roughnav import sweep  # heavy (papermill): see the module docstring

    results_dir = args.results_dir or RESULTS_DIR
    if args.merge_only:
        if args.name is None:
            raise ParameterError("name", "--merge-only needs the --name of a sweep that has run")
        paper = registry.get(args.paper)
        entry = sweep.file_sweeps(args.file or sweep.sweep_file(args.paper)).get(args.name, {})
        profile = args.profile or entry.get("profile", "quick")
        folder = sweep.sweep_folder(paper.paper_id, profile, args.name, results_dir)
        # a sweep that never ran is refused by the merge, before a lock writes anything
        with sweep.sweep_lock(folder) if folder.is_dir() else contextlib.nullcontext():
            _report_merge(*_merge(paper, profile, args.name, results_dir))
        return 0
    definition, options = sweep.resolve(
        args.paper,
        name=args.name,
        grid=args.grid,
        file=args.file,
        profile=args.profile,
        results_dir=results_dir,
        backend=args.backend,
        jobs=args.jobs,
        cpus_per_point=args.cpus_per_point,
        gpus_per_point=args.gpus_per_point,
        address=args.address,
    )
    jobs = definition.jobs()
    sweep.check_name(definition, args.force)
    with sweep.sweep_lock(definition.folder):  # the points and their merge, one writer
        print(f"sweep {definition.name}: {len(jobs)} points -> {definition.folder}")
        outcomes = sweep.run(
            definition,
            jobs,
            options,
            force=args.force,
            progress=not args.no_progress,
            command=sys.argv,
        )
        print()
        print(tabulate(sweep.summary_rows(outcomes), headers="keys"))
        for line in sweep.failure_lines(outcomes):
            print(line)
        _report_merge(*_merge(definition.paper, definition.profile, definition.name, results_dir))
    return 1 if any(o.status == "failed" for o in outcomes) else 0


def _merge(
    paper: registry.Paper, profile: str, name: str, results_dir: Path
) -> tuple[pd.DataFrame, list[Path]]:
    from roughnav import sweep_merge  # heavy (pandas, matplotlib, rliable): see the docstring

    return sweep_merge.write_merged(paper, profile, name, results_dir)


def _report_merge(merged: pd.DataFrame, written: list[Path]) -> None:
    names = ", ".join(p.name for p in written)
    print(f"merged {len(merged)} rows into {written[0].parent}: {names}")


def cmd_evaluate(args: argparse.Namespace) -> int:
    paper = registry.get(args.paper)
    if args.profile not in PROFILES:
        raise ParameterError(
            "profile", f"unknown profile {args.profile!r}; allowed: {', '.join(PROFILES)}"
        )
    if args.episodes <= 0:
        raise ParameterError("episodes", f"must be a positive number, got {args.episodes}")
    if args.seed < 0:
        raise ParameterError("seed", f"must be a non-negative integer, got {args.seed}")
    env = args.env
    if (args.size is None) != (args.traversability is None):
        raise ParameterError("size", "--size and --traversability go together")
    if args.size is not None:
        if env is not None:
            raise ParameterError("env", "give --env or --size with --traversability, not both")
        env = f"{args.size}_{round(args.traversability * 100)}"
    if paper.evaluator is None:
        with_eval = [p.paper_id for p in registry.REGISTRY.values() if p.evaluator]
        raise ParameterError("paper", f"{args.paper} has no evaluator; allowed: {with_eval}")
    module, name = paper.evaluator.split(":")
    evaluate = getattr(importlib.import_module(module), name)
    takes = inspect.signature(evaluate).parameters
    if env is None and takes["env"].default is inspect.Parameter.empty:
        raise ParameterError("env", "required (or --size with --traversability)")
    extra = {}
    if args.waypoints is not None:
        if "waypoints" not in takes:
            raise ParameterError("waypoints", f"{args.paper} takes no --waypoints")
        extra["waypoints"] = args.waypoints
    if env is None:
        result = evaluate(args.profile, episodes=args.episodes, seed=args.seed, agent=args.agent,
                          **extra)  # fmt: skip
    else:
        result = evaluate(args.profile, env, args.episodes, args.seed, args.agent, **extra)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        rows = [{"agent": k, **v} for k, v in result["per_seed"].items()]
        print(tabulate(rows, headers="keys", floatfmt=".3g"))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from roughnav import bench  # heavy (pybullet, matplotlib): see the module docstring

    if args.steps <= 0:
        raise ParameterError("steps", f"must be a positive number, got {args.steps}")
    for env_id in args.envs or []:
        if env_id not in register_envs():
            allowed = ", ".join(register_envs())
            raise ParameterError("envs", f"unknown env {env_id!r}; allowed: {allowed}")
    bench.run(steps=args.steps, env_ids=args.envs)
    return 0


def cmd_check_notebooks() -> int:
    from roughnav import notebooks  # jupytext and nbformat: see the module docstring

    problems = notebooks.check()
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems else 0


def cmd_sync_notebooks() -> int:
    from roughnav import notebooks  # jupytext and nbformat: see the module docstring

    for path in notebooks.sync():
        print(f"wrote {path}")
    return 0


def environment_fault(exc: OSError) -> str:
    """One line on an operating-system error: what failed, on which file."""
    if exc.strerror and exc.filename:
        return f"{exc.strerror}: {exc.filename}"
    return str(exc)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            return cmd_list(args)
        if args.command == "reproduce":
            return cmd_reproduce(args)
        if args.command == "sweep":
            return cmd_sweep(args)
        if args.command == "evaluate":
            return cmd_evaluate(args)
        if args.command == "bench":
            return cmd_bench(args)
        if args.command == "book":
            return cmd_book(args)
        if args.command == "check-notebooks":
            return cmd_check_notebooks()
        if args.command == "sync-notebooks":
            return cmd_sync_notebooks()
    except ParameterError as exc:
        print(f"roughnav: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the environment's fault, not the input's: one line, exit code 1
        print(f"roughnav: error: {environment_fault(exc)}", file=sys.stderr)
        return 1
    parser.error(f"unknown command {args.command!r}")
    return 2
