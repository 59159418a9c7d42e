"""Action maps: how an agent's action becomes the robot's command.

A :class:`~roughnav.envs.base.NavEnv` holds one :class:`ActionMap`. Its ``space`` is the env's
``action_space``; every step the env sends ``command(action)`` to the robot
(:meth:`~roughnav.sim.robots.Robot.apply`) and keeps ``normalise(action)``, the previous-action
vector an observation may carry (``no_action()`` before the first step of an episode). A map
whose numbers come from the robot is completed by :meth:`ActionMap.bind` once the robot exists.

* :class:`ContinuousAffine` -- a Box in [-1, 1] mapped affinely onto a command range, by
  default the robot's ``command_low`` .. ``command_high`` (the generic envs, DDPG, TD3).
* :class:`DiscreteTable` -- a ``Discrete(n)`` action picking one row of a command table (DQN).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from roughnav.sim.robots import Robot

__all__ = ["ActionMap", "ContinuousAffine", "DiscreteTable"]


class ActionMap(ABC):
    """Turns an agent's action into the robot's command.

    Attributes:
        space: the gymnasium action space the agent acts in.
        size: length of the command and of the previous-action vector.
    """

    space: gym.spaces.Space[Any]
    size: int

    @abstractmethod
    def command(self, action: Any) -> np.ndarray:
        """The robot's command (float64, ``size`` numbers, e.g. (v, omega)) for ``action``."""

    @abstractmethod
    def normalise(self, action: Any) -> np.ndarray:
        """``action`` as the previous-action vector observations carry (float32, ``size``
        numbers in [-1, 1])."""

    def no_action(self) -> np.ndarray:
        """The previous-action vector before the first step of an episode: zeros."""
        return np.zeros(self.size, dtype=np.float32)

    def bind(self, robot: Robot) -> ActionMap:
        """This map for ``robot`` (called once the env has built it); by default itself."""
        return self


class ContinuousAffine(ActionMap):
    """``Box(-1, 1, (n,))`` float32, clipped to [-1, 1] and mapped affinely onto a range.

    ``u = low + (a + 1) / 2 (high - low)`` per dimension: -1 gives ``low``, +1 ``high``. The
    previous-action vector is the clipped action. ``high - low`` is taken in the bounds' own
    dtype (the robots' float32 ``command_low`` / ``command_high``), the rest in float64.

    Args:
        low, high: the commands of the actions -1 and +1. Both None (the default): the
            robot's ``command_low`` and ``command_high``, taken by :meth:`bind`; until then
            the map has the space but no range.
        size: the number of dimensions when ``low`` and ``high`` are None.
    """

    def __init__(
        self,
        low: Sequence[float] | np.ndarray | None = None,
        high: Sequence[float] | np.ndarray | None = None,
        *,
        size: int = 2,
    ) -> None:
        if (low is None) != (high is None):
            raise ValueError("low and high: give both or neither")
        self.low: np.ndarray | None = None
        self.span: np.ndarray | None = None
        if low is not None and high is not None:
            low_arr, high_arr = np.asarray(low), np.asarray(high)
            if low_arr.ndim != 1 or low_arr.shape != high_arr.shape:
                raise ValueError(f"low and high must be 1-D of one shape, got {low!r}, {high!r}")
            self.low = low_arr.astype(np.float64)
            self.span = (high_arr - low_arr).astype(np.float64)
            size = len(low_arr)
        self.size = size
        self.space = gym.spaces.Box(-1.0, 1.0, shape=(size,), dtype=np.float32)

    def bind(self, robot: Robot) -> ContinuousAffine:
        """Itself when it has a range, else the map onto ``robot``'s command range (with this
        map's ``space``, the very object, so a seeded action space stays the env's)."""
        if self.low is not None:
            return self
        bound = ContinuousAffine(robot.command_low, robot.command_high)
        if bound.size != self.size:
            raise ValueError(f"the robot takes {bound.size} commands, this map has {self.size}")
        bound.space = self.space
        return bound

    def command(self, action: Any) -> np.ndarray:
        if self.low is None or self.span is None:
            raise RuntimeError("ContinuousAffine without low/high: bind() it to a robot first")
        a = self._clipped(action)
        return self.low + 0.5 * (a + 1.0) * self.span

    def normalise(self, action: Any) -> np.ndarray:
        return self._clipped(action).astype(np.float32)

    def _clipped(self, action: Any) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.size < self.size:
            raise ValueError(f"action must have {self.size} numbers, got {action!r}")
        return np.clip(a[: self.size], -1.0, 1.0)

    def __repr__(self) -> str:
        if self.low is None or self.span is None:
            return f"ContinuousAffine(size={self.size})"
        return f"ContinuousAffine(low={self.low.tolist()}, high={(self.low + self.span).tolist()})"


class DiscreteTable(ActionMap):
    """``Discrete(n)``: action i sends row i of ``commands``.

    Args:
        commands: n commands, each ``size`` numbers (e.g. (v, omega)).
        normalised: the previous-action vector of each action (n rows of ``size`` numbers);
            None: each command divided by its column's largest magnitude (a column of zeros
            stays zero).
    """

    def __init__(
        self,
        commands: Sequence[Sequence[float]] | np.ndarray,
        normalised: Sequence[Sequence[float]] | np.ndarray | None = None,
    ) -> None:
        table = np.array(commands, dtype=np.float64)
        if table.ndim != 2 or len(table) == 0:
            raise ValueError(f"commands must be a non-empty table of commands, got {commands!r}")
        if normalised is None:
            scale = np.abs(table).max(axis=0)
            normalised = table / np.where(scale > 0.0, scale, 1.0)
        prev = np.array(normalised, dtype=np.float64)
        if prev.shape != table.shape:
            raise ValueError(f"normalised must have the shape {table.shape}, got {prev.shape}")
        self.commands = table
        self.normalised = prev.astype(np.float32)
        self.size = table.shape[1]
        self.space = gym.spaces.Discrete(len(table))

    def index(self, action: Any) -> int:
        """``action`` as a row index; a ValueError outside 0 .. n - 1."""
        a = int(action)
        if not 0 <= a < len(self.commands):
            raise ValueError(f"action must be in 0..{len(self.commands) - 1}, got {action!r}")
        return a

    def command(self, action: Any) -> np.ndarray:
        return self.commands[self.index(action)].copy()

    def normalise(self, action: Any) -> np.ndarray:
        return self.normalised[self.index(action)].copy()

    def __repr__(self) -> str:
        return f"DiscreteTable({self.commands.tolist()})"
