"""How the suite splits over processes: ``make test`` runs the ``serial`` tests alone, then the
rest under pytest-xdist (``-n 2 --dist loadgroup``), one test per core.

- ``serial``: tests whose fixture writes a package into ``roughnav/papers`` (the registry of
  every other process would import it half-written, and every run's fingerprint, which hashes
  the package's sources, would change under a concurrent test).
- ``xdist_group("notebooks")``: the smoke runs of the notebooks and the sweeps of them share
  one worker and the runs with the instructor's solutions another (``exercises``); the
  notebook tests are most of the suite's time, and in one group they were its critical path
  (session 16, a fresh clone: the eleven slowest of them took 1,139 s of a parallel pass of
  1,230 s). No test times itself: budgets are measured, not asserted.
- ``xdist_group("ray")``: the tests that start a local Ray instance, one at a time.
"""

from __future__ import annotations

import pytest

SERIAL = {"test_experiment.py": "toy", "test_house.py": "toy_paper"}
"""Test file -> the fixture of that file that writes into ``roughnav/papers``."""
NOTEBOOKS = {
    "test_notebooks.py": ("test_notebook_runs_at_smoke_profile",),
    "test_sweep.py": (
        "test_a_book_notebook_sweeps_at_smoke_and_its_figure_reads_the_merge",
        "test_local_sweep_of_a_notebook_writes_points_then_merges_and_resumes",
        "test_a_failed_point_names_its_cell_keeps_its_notebook_and_exits_1",
        "test_an_interrupted_sweep_resumes_with_only_the_missing_points",
    ),
    "test_reliability.py": (
        "test_a_notebook_runs_in_its_folder_with_portable_paths_and_a_quiet_console",
        "test_a_killed_sweep_takes_its_workers_and_their_kernels_with_it",
    ),
}
"""Test file -> its tests that execute notebooks, but for the exercise runs."""
EXERCISES = {"test_notebooks.py": ("test_every_exercise_passes_with_the_instructors_solutions",)}
"""Test file -> its tests that execute notebooks with the solutions filled in."""
RAY = {
    "test_sweep.py": ("test_ray_backend_runs_the_notebook_in_ray_workers",),
    "test_reliability.py": ("test_a_local_ray_instance_listens_on_loopback_only",),
}


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "serial: writes into the package; run alone, outside pytest-xdist"
    )


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        name, test = item.path.name, getattr(item, "originalname", item.name)
        if SERIAL.get(name) in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.serial)
        elif test in NOTEBOOKS.get(name, ()):
            item.add_marker(pytest.mark.xdist_group("notebooks"))
        elif test in EXERCISES.get(name, ()):
            item.add_marker(pytest.mark.xdist_group("exercises"))
        elif test in RAY.get(name, ()):
            item.add_marker(pytest.mark.xdist_group("ray"))
