"""The book (issue 21): results/README.md generated from the results, the static HTML site,
and every page of it opened in headless Chromium."""

import json
import shutil
from pathlib import Path

import pytest

from roughnav import book, cli, registry, runner
from roughnav.paths import RESULTS_DIR
from roughnav.verdicts import COLUMNS

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
INSTALL = "apt-get install -y chromium chromium-driver"
FIGURE = next(RESULTS_DIR.rglob("*.png"))


def _results(tmp_path: Path, verdict: str = "not reproduced") -> Path:
    """A results folder with one complete ddpg_mapless quick run: a run record, a
    paper-vs-ours table (the headline claim twice: the paper's setup, then a variant), a
    figure, a replay and the executed notebook."""
    import pandas as pd

    results = tmp_path / "results"
    folder = results / "ddpg_mapless" / "quick"
    folder.mkdir(parents=True)
    record = {"paper_id": "ddpg_mapless", "status": "complete", "wall_seconds": 80.0,
              "from_scratch_seconds": 700.0, "reused_agents": 6,
              "git": {"commit": "0123456789abcdef", "dirty": False}}  # fmt: skip
    (folder / "run.json").write_text(json.dumps(record))
    rule = json.dumps({"rule": {"metric": "success_unseen1"}})
    rows = [
        {"id": "success_unseen1", "claim": "Reaches 100 % of targets.", "ours": 0.9,
         "ci_low": 0.8, "ci_high": 0.95, "ci_method": "two-level bootstrap",
         "n": "3 seeds × 100 targets", "verdict": verdict, "rule_spec": rule},
        {"id": "success_unseen1", "claim": "Reaches 100 % (variant).", "ours": 0.4,
         "ci_low": 0.1, "ci_high": 0.6, "ci_method": "seeds", "n": "3 seeds",
         "verdict": "not reproduced", "rule_spec": rule},
        {"id": "other", "claim": "Something else.", "verdict": "not tested", "rule_spec": "{}"},
    ]  # fmt: skip
    pd.DataFrame(rows).reindex(columns=[*COLUMNS, "rule_spec"]).to_csv(
        folder / "reported_vs_ours.csv", index=False
    )
    shutil.copy(FIGURE, folder / "fig3_training_curves.png")
    (folder / "replay_unseen1.html").write_text(
        "<!DOCTYPE html><html><head><title>replay</title></head>"
        "<body><canvas width='10' height='10'></canvas></body></html>"
    )
    shutil.copy(registry.get("ddpg_mapless").notebook, folder / "ddpg_mapless.ipynb")
    return results


def test_the_glance_rows_come_from_the_records_and_the_verdict_tables(tmp_path, monkeypatch):
    monkeypatch.setattr(book, "PLANNED", {"future_paper": "A paper to come"})
    results = _results(tmp_path)
    rows = {(r.paper_id, r.profile): r for r in book.glance_rows(results)}
    row = rows[("ddpg_mapless", "quick")]
    assert row.claim == "Reaches 100 % of targets."  # the paper's setup, not the variant
    assert (row.ours, row.ci, row.n) == (0.9, (0.8, 0.95), "3 seeds × 100 targets")
    assert row.verdict == "not reproduced"
    assert row.verdict_counts == {"not reproduced": 1, "not tested": 1}
    assert (row.from_scratch_seconds, row.reused_agents, row.commit) == (700.0, 6, "0123456")
    assert row.figures == ("ddpg_mapless/quick/fig3_training_curves.png",)
    assert row.replays == ("ddpg_mapless/quick/replay_unseen1.html",)
    # every other registered paper has no results here, and says so
    for paper_id in registry.REGISTRY:
        if paper_id != "ddpg_mapless":
            assert rows[(paper_id, None)].claim == ""
    text = book.index_markdown(results)
    assert "0.9 [0.8, 0.95]" in text and "**not reproduced**" in text
    assert "1 not reproduced, 1 not tested" in text
    assert "700 s (11.7 min), 6 agents reused" in text
    assert "[notebook](ddpg_mapless/quick/ddpg_mapless.ipynb)" in text
    assert "no results yet: run `roughnav reproduce --papers td3_skid_steer`" in text
    assert "future_paper" in text and "no notebook yet" in text
    # a changed verdict changes the page: nothing in it is typed
    other = book.index_markdown(_results(tmp_path / "b", verdict="inconclusive"))
    assert "**inconclusive**" in other and "**not reproduced**" not in other


def test_reproduce_rewrites_the_glance_page_and_book_index_only_too(tmp_path, monkeypatch):
    results = _results(tmp_path)
    monkeypatch.setattr(runner, "reproduce", lambda jobs, **kwargs: [])
    args = ["reproduce", "--papers", "ddpg_mapless", "--profile", "quick", "--no-progress",
            "--results-dir", str(results)]  # fmt: skip
    assert cli.main(args) == 0
    assert (results / book.INDEX).read_text() == book.index_markdown(results)
    (results / book.INDEX).write_text("edited by hand")
    assert cli.main(["book", "--index-only", "--results-dir", str(results)]) == 0
    assert (results / book.INDEX).read_text() == book.index_markdown(results)


def test_the_committed_glance_page_is_the_generated_one():
    index = RESULTS_DIR / book.INDEX
    assert index.exists(), "run `roughnav book --index-only` (or roughnav reproduce)"
    assert index.read_text() == book.index_markdown(RESULTS_DIR), "results/README.md is stale"


def test_the_site_has_an_index_and_a_page_per_result_with_no_network_reference(tmp_path):
    out = tmp_path / "book"
    index = book.build(RESULTS_DIR, out)
    assert index == out / "index.html"
    rows = [r for r in book.glance_rows(RESULTS_DIR) if r.profile is not None]
    assert rows, "the committed results have no complete run"
    for row in rows:
        page = (out / book.page_name(row.paper_id, row.profile)).read_text()
        assert f"notebooks/{row.paper_id}.ipynb" in page  # the notebook it was executed from
        for replay in row.replays:
            assert (out / replay).is_file() and f'src="{replay}"' in page
        for figure in row.figures:
            assert (out / figure).is_file()
    for html_file in out.rglob("*.html"):
        text = html_file.read_text()
        assert 'src="http' not in text and 'href="http' not in text.split("<main>")[0]


# --- the browser test ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    if not (CHROMIUM.exists() and CHROMEDRIVER.exists()):
        pytest.skip(f"no headless Chromium here: install it with `{INSTALL}` (as root)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                "--allow-file-access-from-files", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", "--window-size=1400,1000"):  # fmt: skip
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def _open(driver, path: Path) -> list[str]:
    """Open ``path``; the problems found: console errors, broken images and links."""
    driver.get_log("browser")  # drop what earlier pages logged
    driver.get(path.resolve().as_uri())
    driver.execute_script("return document.readyState")
    problems = []
    if not driver.title:
        problems.append("no title: the page did not load")
    for entry in driver.get_log("browser"):
        if entry["level"] == "SEVERE":
            problems.append(f"console: {entry['message'][:200]}")
    broken = driver.execute_script(
        "return Array.from(document.images)"
        ".filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src.slice(0, 100))"
    )
    problems += [f"broken image {src}" for src in broken]
    links = driver.execute_script(
        "return Array.from(document.links).map(a => a.href).filter(h => h.startsWith('file:'))"
    )
    for href in links:
        target = Path(href.split("#")[0].removeprefix("file://"))
        if not target.exists():
            problems.append(f"broken link {href}")
    return problems


def _canvas(driver) -> int:
    return driver.execute_script("return document.getElementsByTagName('canvas').length")


def test_every_page_of_the_book_loads_in_a_real_browser(browser, tmp_path):
    out = book.build(RESULTS_DIR, book.BUILD_DIR).parent
    problems = {}
    pages = sorted(out.glob("*.html"))
    assert len(pages) >= 2, "an index and at least one paper page"
    for page in pages:
        problems[page.name] = _open(browser, page)
        frames = browser.find_elements("css selector", "iframe.replay")
        for frame in frames:  # a replay embedded in a paper's page draws its canvas
            browser.switch_to.frame(frame)
            if not _canvas(browser):
                problems[page.name].append(f"replay {frame.get_attribute('src')}: no canvas")
            browser.switch_to.default_content()
        if page.name == "index.html":
            browser.save_screenshot(str(out / "screenshot_index.png"))
    replays = sorted(p for p in out.rglob("*.html") if p.parent != out)
    assert replays, "the committed results have no replay"
    for replay in replays:
        problems[str(replay.relative_to(out))] = _open(browser, replay) + (
            [] if _canvas(browser) else ["no canvas: the replay did not draw"]
        )
    browser.save_screenshot(str(out / "screenshot_replay.png"))
    assert {k: v for k, v in problems.items() if v} == {}
    assert (out / "screenshot_index.png").stat().st_size > 10_000


def test_the_browser_check_fails_on_a_broken_page(browser, tmp_path):
    page = tmp_path / "broken.html"
    page.write_text(
        "<!DOCTYPE html><html><head><title>broken</title></head><body>"
        "<img src='missing.png'><a href='nowhere.html'>x</a>"
        "<script>undefinedFunction();</script></body></html>"
    )
    problems = _open(browser, page)
    assert any(p.startswith("console:") for p in problems)
    assert any(p.startswith("broken image") for p in problems)
    assert any(p.startswith("broken link") for p in problems)
