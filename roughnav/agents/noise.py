"""Exploration noise whose scale follows a schedule over training steps."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.noise import ActionNoise


class DecayingGaussianNoise(ActionNoise):
    """Gaussian action noise held at ``sigma_start`` for ``hold_steps`` calls, then decayed
    geometrically to ``sigma_end`` at ``end_steps`` and held there.

    Yuan's code (ddpg_stage_1.py, lines 31-62) keeps the variance at 1 for 50k steps and then
    multiplies it by 0.9999 every 5 steps; over a 150k-step run that is a hold for the first
    third and a geometric decay to about 0.135. The noise draws from its own seeded generator.
    """

    def __init__(
        self,
        size: int,
        sigma_start: float,
        sigma_end: float,
        hold_steps: int,
        end_steps: int,
        seed: int = 0,
    ) -> None:
        if not 0.0 < sigma_end <= sigma_start:
            raise ValueError(f"need 0 < sigma_end <= sigma_start, got {sigma_end}, {sigma_start}")
        if not 0 <= hold_steps < end_steps:
            raise ValueError(f"need 0 <= hold_steps < end_steps, got {hold_steps}, {end_steps}")
        super().__init__()
        self.size = size
        self.sigma_start, self.sigma_end = sigma_start, sigma_end
        self.hold_steps, self.end_steps = hold_steps, end_steps
        self.steps = 0
        self._rng = np.random.default_rng(seed)

    @property
    def sigma(self) -> float:
        """The current standard deviation."""
        if self.steps <= self.hold_steps:
            return self.sigma_start
        frac = min((self.steps - self.hold_steps) / (self.end_steps - self.hold_steps), 1.0)
        return float(self.sigma_start * (self.sigma_end / self.sigma_start) ** frac)

    def __call__(self) -> np.ndarray:
        sigma = self.sigma
        self.steps += 1
        return self._rng.normal(0.0, sigma, self.size)

    def reset(self) -> None:
        """Episode boundaries do not change the schedule."""


class LinearDecayGaussianNoise(ActionNoise):
    """Gaussian action noise whose std falls linearly from ``sigma_start`` to ``sigma_end``
    over ``decay_steps`` calls and then stays there.

    Cimurs et al.'s TD3 code (``train_velodyne_td3.py``): ``expl_noise`` 1 → 0.1, reduced by
    ``(1 - 0.1) / 500000`` every step. Draws from its own seeded generator.
    """

    def __init__(
        self, size: int, sigma_start: float, sigma_end: float, decay_steps: int, seed: int = 0
    ) -> None:
        if not 0.0 <= sigma_end <= sigma_start:
            raise ValueError(f"need 0 <= sigma_end <= sigma_start, got {sigma_end}, {sigma_start}")
        if decay_steps < 1:
            raise ValueError(f"decay_steps must be >= 1, got {decay_steps!r}")
        super().__init__()
        self.size = size
        self.sigma_start, self.sigma_end, self.decay_steps = sigma_start, sigma_end, decay_steps
        self.steps = 0
        self._rng = np.random.default_rng(seed)

    @property
    def sigma(self) -> float:
        """The current standard deviation."""
        frac = min(self.steps / self.decay_steps, 1.0)
        return float(self.sigma_start + frac * (self.sigma_end - self.sigma_start))

    def __call__(self) -> np.ndarray:
        sigma = self.sigma
        self.steps += 1
        return self._rng.normal(0.0, sigma, self.size)

    def reset(self) -> None:
        """Episode boundaries do not change the schedule."""
