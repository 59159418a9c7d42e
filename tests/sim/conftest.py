"""Shared fixtures of the simulation tests."""

from collections.abc import Iterator

import pytest

from roughnav.sim.world import World


@pytest.fixture
def world() -> Iterator[World]:
    """A 10 Hz control world (24 physics steps of 1/240 s, 10 solver iterations) with flat
    ground."""
    w = World(physics_hz=240.0, substeps=24, solver_iterations=10)
    w.add_ground()
    yield w
    w.close()
