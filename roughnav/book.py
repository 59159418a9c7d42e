"""The book around the notebooks: ``results/README.md``, the results at a glance.

:func:`write_index` writes it from what ``results/`` holds, never from anything typed: one row
per paper and profile with the paper's headline claim, our number with its 95 % CI, the CI's
method and n, the verdict in the protocol's vocabulary (:mod:`roughnav.verdicts`), how many of
the paper's claims got each verdict, the compute time from scratch and the commit the results
were made at, with links to the executed notebook, its figures and its 3-D replays. A paper
without results says so and names the command that makes them. ``roughnav reproduce`` rewrites
it at the end of every run, ``roughnav book --index-only`` on demand.

:func:`build` makes the static HTML book (``make book``) from the executed notebooks in
``results/``: an index page with the glance table and the table of contents, one page per paper
and profile (the executed notebook through nbconvert's ``basic`` template, its figures inline,
its replays embedded), the figures and replays copied beside them. Every page is plain HTML and
CSS with no script or font from the network, so the book opens from ``file://`` offline.
"""

from __future__ import annotations

import csv
import html
import json
import os
import re
import shutil
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from roughnav import registry
from roughnav.config import PROFILES, Paper
from roughnav.paths import REPO_ROOT, RESULTS_DIR
from roughnav.records import read_record
from roughnav.verdicts import VOCABULARY

PLANNED: dict[str, str] = {}
"""Papers of the workbook that have no notebook yet, by the id they will have (none: all
five papers have theirs)."""
BUILD_DIR = REPO_ROOT / "build" / "book"
"""Where ``make book`` writes the site (git ignores build/)."""
INDEX = "README.md"
"""The glance page's file name inside the results folder."""
VERDICTS_FILE = "reported_vs_ours.csv"
"""A notebook's paper-vs-ours table (:func:`roughnav.verdicts.save`)."""

__all__ = [
    "BUILD_DIR",
    "INDEX",
    "PLANNED",
    "GlanceRow",
    "build",
    "glance_rows",
    "index_markdown",
    "page_name",
    "write_index",
]


@dataclass(frozen=True)
class GlanceRow:
    """One paper at one profile, as the glance table shows it (``profile`` None: no results)."""

    paper_id: str
    title: str
    profile: str | None = None
    claim: str = ""
    ours: float | None = None
    ci: tuple[float, float] | None = None
    ci_method: str = ""
    n: str = ""
    verdict: str = ""
    verdict_counts: dict[str, int] = field(default_factory=dict)
    from_scratch_seconds: float | None = None
    reused_agents: int = 0
    commit: str = ""
    dirty: bool = False
    notebook: str = ""
    figures: tuple[str, ...] = ()
    replays: tuple[str, ...] = ()


def headline_claim(paper: Paper) -> str:
    """The claim id or metric the glance table leads with: the config's ``HEADLINE_CLAIM``,
    else its ``HEADLINE`` metric."""
    return paper.config.HEADLINE_CLAIM or paper.config.HEADLINE


def _verdict_rows(folder: Path) -> list[dict[str, str]]:
    path = folder / VERDICTS_FILE
    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _metric(row: dict[str, str]) -> str:
    try:
        return str((json.loads(row.get("rule_spec") or "{}").get("rule") or {}).get("metric"))
    except ValueError:
        return ""


def _number(text: str | None) -> float | None:
    try:
        value = float(text) if text not in (None, "") else None
    except ValueError:
        return None
    return value if value is None or value == value else None  # NaN: no number


def _profile_row(paper: Paper, profile: str, folder: Path, results_dir: Path) -> GlanceRow:
    record = read_record(folder) or {}
    rows = _verdict_rows(folder)
    main = {}  # each claim's first row: the paper's own setup, before any variant row
    for row in rows:
        main.setdefault(row["id"], row)
    key = headline_claim(paper)
    lead = next((r for r in main.values() if key in (r["id"], _metric(r))), None)
    git = record.get("git") or {}

    def rel(path: Path) -> str:
        return Path(os.path.relpath(path, results_dir)).as_posix()

    low, high = (_number(lead.get("ci_low")), _number(lead.get("ci_high"))) if lead else (None,) * 2
    return GlanceRow(
        paper_id=paper.paper_id,
        title=paper.title,
        profile=profile,
        claim=lead["claim"] if lead else f"(no claim judges the headline metric {key})",
        ours=_number(lead.get("ours")) if lead else None,
        ci=(low, high) if low is not None and high is not None else None,
        ci_method=lead.get("ci_method", "") if lead else "",
        n=lead.get("n", "") if lead else "",
        verdict=lead.get("verdict", "") if lead else "",
        verdict_counts=dict(Counter(r["verdict"] for r in main.values())),
        from_scratch_seconds=record.get("from_scratch_seconds", record.get("wall_seconds")),
        reused_agents=int(record.get("reused_agents") or 0),
        commit=(git.get("commit") or "")[:7],
        dirty=bool(git.get("dirty")),
        notebook=rel(folder / f"{paper.paper_id}.ipynb"),
        figures=tuple(rel(p) for p in sorted(folder.glob("*.png"))),
        replays=tuple(rel(p) for p in sorted(folder.glob("*.html"))),
    )


def glance_rows(results_dir: Path = RESULTS_DIR) -> list[GlanceRow]:
    """Every registered paper's completed results under ``results_dir``, profile by profile
    (smoke, quick, paper), or one row saying it has none."""
    out = []
    for paper in registry.REGISTRY.values():
        found = []
        for profile in PROFILES:
            folder = results_dir / paper.paper_id / profile
            record = read_record(folder)
            if record is not None and record.get("status") == "complete":
                found.append(_profile_row(paper, profile, folder, results_dir))
        out.extend(found or [GlanceRow(paper.paper_id, paper.title)])
    out += [GlanceRow(pid, title, notebook="") for pid, title in PLANNED.items()
            if pid not in registry.REGISTRY]  # fmt: skip
    return out


def _ours(row: GlanceRow) -> str:
    if row.ours is None:
        return "–"
    text = f"{row.ours:.3g}"
    if row.ci is not None:
        text += f" [{row.ci[0]:.3g}, {row.ci[1]:.3g}]"
    return text


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{counts[v]} {v}" for v in VOCABULARY if counts.get(v))


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def page_name(paper_id: str, profile: str) -> str:
    """The book's page of a paper at a profile."""
    return f"{paper_id}-{profile}.html"


def _links(row: GlanceRow, pages: bool = False) -> str:
    assert row.profile is not None
    if pages:
        links = [f"[page]({page_name(row.paper_id, row.profile)})"]
    else:
        links = [f"[notebook]({row.notebook})"]
    links += [f"[{Path(f).stem}]({f})" for f in row.figures]
    links += [f"[3-D replay: {Path(f).stem}]({f})" for f in row.replays]
    return " · ".join(links)


def index_markdown(results_dir: Path = RESULTS_DIR, *, pages: bool = False) -> str:
    """The glance page: how it was made, then the table (``pages``: each row links to the
    book's page rather than the executed notebook)."""
    lines = [
        "# Results at a glance",
        "",
        "Generated by `roughnav reproduce` (and `roughnav book --index-only`) from the run "
        "records, metrics and paper-vs-ours tables in this folder; do not edit by hand. "
        "Verdicts use the protocol's vocabulary (README, *Verdicts*): the headline claim's "
        "verdict first, then how many of the paper's claims got each verdict. Each CI says "
        "its method and n (seeds × episodes). *From scratch* is the run's wall time plus the "
        "training time of every agent it reused.",
        "",
        "| Paper | Profile | Headline claim | Ours [95 % CI] | n · CI method | Verdict "
        "| All claims | From scratch | Commit | Links |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in glance_rows(results_dir):
        if row.profile is None and row.paper_id not in registry.REGISTRY:
            lines.append(f"| {_cell(row.title)} (`{row.paper_id}`) | – | no notebook yet "
                         "| | | | | | | |")  # fmt: skip
            continue
        if row.profile is None:
            lines.append(
                f"| {_cell(row.title)} (`{row.paper_id}`) | – | no results yet: run "
                f"`roughnav reproduce --papers {row.paper_id}` | | | | | | | |"
            )
            continue
        seconds = row.from_scratch_seconds
        scratch = "–" if seconds is None else f"{seconds:.0f} s ({seconds / 60:.1f} min)"
        if row.reused_agents:
            scratch += f", {row.reused_agents} agents reused"
        commit = row.commit + (" (uncommitted changes)" if row.dirty else "")
        lines.append(
            "| "
            + " | ".join(
                _cell(c)
                for c in (
                    f"{row.title} (`{row.paper_id}`)",
                    row.profile,
                    row.claim,
                    _ours(row),
                    f"{row.n} · {row.ci_method}" if row.n else row.ci_method,
                    f"**{row.verdict}**" if row.verdict else "–",
                    _counts(row.verdict_counts),
                    scratch,
                    commit,
                    _links(row, pages),
                )
            )
            + " |"
        )
    return "\n".join(lines) + "\n"


def write_index(results_dir: Path = RESULTS_DIR) -> Path:
    """Write ``results_dir/README.md`` (through a temporary file and a rename)."""
    results_dir.mkdir(parents=True, exist_ok=True)
    path = results_dir / INDEX
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(index_markdown(results_dir))
    os.replace(tmp, path)
    return path


# --------------------------------------------------------------------------------------------
# The static HTML book
# --------------------------------------------------------------------------------------------

STYLE = """
body {font: 15px/1.5 system-ui, sans-serif; color: #222; margin: 0; display: flex;}
nav {width: 16em; flex: none; padding: 1em; background: #f4f4f0; min-height: 100vh;
     box-sizing: border-box; font-size: 14px;}
nav a {display: block; margin: 0.2em 0;}
main {padding: 1em 2em; min-width: 0; flex: 1; max-width: 75em;}
table {border-collapse: collapse; margin: 0.5em 0; font-size: 13px;}
th, td {border: 1px solid #ccc; padding: 0.25em 0.5em; vertical-align: top; text-align: left;}
img {max-width: 100%;}
pre {background: #f7f7f7; padding: 0.5em; overflow-x: auto; font-size: 12px;}
.jp-InputPrompt, .jp-OutputPrompt {display: none;}
.jp-CodeCell .jp-InputArea {border-left: 3px solid #ddd; margin: 0.5em 0;}
iframe.replay {width: 100%; height: 32em; border: 1px solid #ccc;}
.source {font-size: 13px; color: #555;}
"""


def _page(title: str, nav: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>\n"
        f"<body>\n<nav>{nav}</nav>\n<main>\n{body}\n</main>\n</body>\n</html>\n"
    )


def _nav(rows: list[GlanceRow]) -> str:
    items = ['<strong><a href="index.html">roughnav: the book</a></strong>', "<p>Contents</p>"]
    for row in rows:
        if row.profile is None:
            items.append(f"<span>{html.escape(row.paper_id)} (no results yet)</span>")
        else:
            href = page_name(row.paper_id, row.profile)
            items.append(f'<a href="{href}">{html.escape(row.paper_id)} ({row.profile})</a>')
    return "\n".join(items)


def _notebook_body(notebook: Path) -> str:
    """The executed notebook as HTML: nbconvert's ``basic`` template (markup only, no script),
    outputs' images inline as data URIs; widget state (progress bars) dropped, since its
    renderer would load from the network."""
    import nbformat  # heavy (nbconvert, mistune): only when a book is built
    from nbconvert import HTMLExporter  # heavy: only when a book is built

    nb = nbformat.read(notebook, as_version=4)
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            output.get("data", {}).pop("application/vnd.jupyter.widget-view+json", None)
    body, _ = HTMLExporter(template_name="basic").from_notebook_node(nb)
    return body


_LOCAL_LINK = re.compile(r'(href|src)="(?![a-z][a-z0-9+.-]*:|#|/)([^"]+)"')


def _localised(body: str, results_dir: Path, folder: Path, site: Path) -> str:
    """``body`` with each link or source relative to the notebook's results folder (a replay,
    a table, a GIF the notebook names) pointing at a copy in the site's folder of that name."""

    def rewrite(match: re.Match[str]) -> str:
        attribute, target = match.groups()
        source = results_dir / folder / html.unescape(target)
        if not source.is_file():
            return match.group(0)
        copy = site / folder / html.unescape(target)
        if not copy.exists():
            copy.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, copy)
        return f'{attribute}="{html.escape((folder / html.unescape(target)).as_posix())}"'

    return _LOCAL_LINK.sub(rewrite, body)


def build(results_dir: Path = RESULTS_DIR, out_dir: Path = BUILD_DIR) -> Path:
    """Build the static book from ``results_dir`` into ``out_dir`` (replaced whole, through a
    temporary folder); return the index page."""
    import mistune  # only when a book is built

    rows = glance_rows(results_dir)
    nav = _nav(rows)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_dir.with_name(f".{out_dir.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    markdown = mistune.create_markdown(plugins=["table"])
    for row in rows:
        if row.profile is None:
            continue
        for rel in (*row.figures, *row.replays):
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(results_dir / rel, tmp / rel)
        source = os.path.relpath(REPO_ROOT / "notebooks" / f"{row.paper_id}.ipynb", out_dir)
        executed = os.path.relpath(results_dir / row.notebook, out_dir)
        header = (
            f'<h1>{html.escape(row.title)}</h1>\n<p class="source">Profile '
            f"<strong>{row.profile}</strong>, commit {html.escape(row.commit)}. Executed from "
            f'<a href="{html.escape(Path(source).as_posix())}">notebooks/{row.paper_id}.ipynb'
            f"</a> (open it in JupyterLab with <code>make lab</code>); the executed notebook: "
            f'<a href="{html.escape(Path(executed).as_posix())}">{html.escape(row.notebook)}</a>'
            f". Headline: {html.escape(row.claim)} Ours {html.escape(_ours(row))}, "
            f"<strong>{html.escape(row.verdict or 'no verdict')}</strong>.</p>\n"
        )
        replays = "".join(
            f"<h2>3-D replay: {html.escape(Path(r).stem)}</h2>\n"
            f'<p><a href="{html.escape(r)}">open on its own page</a></p>\n'
            f'<iframe class="replay" src="{html.escape(r)}" title="{html.escape(Path(r).stem)}">'
            "</iframe>\n"
            for r in row.replays
        )
        folder = Path(row.notebook).parent
        notebook = _localised(_notebook_body(results_dir / row.notebook), results_dir, folder, tmp)
        body = header + replays + notebook
        page = _page(f"{row.paper_id} ({row.profile})", nav, body)
        (tmp / page_name(row.paper_id, row.profile)).write_text(page)
    index = markdown(index_markdown(results_dir, pages=True))
    (tmp / "index.html").write_text(_page("roughnav: results at a glance", nav, str(index)))
    if out_dir.exists():
        shutil.rmtree(out_dir)
    os.replace(tmp, out_dir)
    return out_dir / "index.html"
