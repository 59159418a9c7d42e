"""Driving and recording, and the samples the models are fitted on.

A recording (:class:`Recording`, saved as one ``.npz``) holds, step by step, the camera frame
the policy saw (uint8), the steering it applied, the class the vehicle then measured (the
self-supervised label), the generator's class under it (for checking only), its pose, and the
episode the step belongs to. Samples for the models are index arrays into it:
:func:`terrain_samples` (a state, the next H actions, the H labels that followed) and
:func:`hindsight_goals` / :func:`final_goals` (a state, a goal relabelled from the same
trajectory, the H actions recorded from there).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from roughnav.envs.offroad import OffRoadNavEnv

Act = Callable[[dict[str, np.ndarray]], np.ndarray]


def make_env(image_width: int, image_height: int, physics_hz: float) -> OffRoadNavEnv:
    """The paper's env (``roughnav/OffRoadNav-v0``'s class, unwrapped: drives set their own
    limits) at the run's image size and physics rate."""
    return OffRoadNavEnv(image_size=(image_width, image_height), physics_hz=physics_hz)


@dataclass
class Recording:
    """Steps of driving, in order; ``episode`` tells the trajectories apart.

    Attributes:
        frames: ``(N, H, W)`` uint8, the newest camera frame before each step's action.
        first: ``(N,)`` bool, the first step of an episode (its frame stack is that frame
            repeated).
        actions: ``(N,)`` float32 steering applied.
        labels: ``(N,)`` int8 measured class after the step (0 smooth .. 3 collision).
        true_class: ``(N,)`` int8 generator's class under the vehicle after the step.
        rms: ``(N,)`` float32 RMS acceleration of the step's window (m/s²).
        poses: ``(N, 3)`` float32 x, y, yaw before the step.
        episode: ``(N,)`` int32 episode index.
    """

    frames: np.ndarray
    first: np.ndarray
    actions: np.ndarray
    labels: np.ndarray
    true_class: np.ndarray
    rms: np.ndarray
    poses: np.ndarray
    episode: np.ndarray

    def save(self, path: Path) -> None:
        with open(path, "wb") as fh:
            np.savez_compressed(fh, **{f.name: getattr(self, f.name) for f in fields(self)})

    @classmethod
    def load(cls, path: Path) -> Recording:
        with np.load(path) as data:
            return cls(**{f.name: data[f.name] for f in fields(cls)})

    def __len__(self) -> int:
        return len(self.actions)

    def stacks(self, index: np.ndarray, frames: int) -> np.ndarray:
        """The observation stacks ``(B, frames, H, W)`` float32 in [0, 1] of steps ``index``:
        the step's frame and the ``frames - 1`` before it, the episode's first repeated."""
        index = np.asarray(index)
        out = np.empty((len(index), frames, *self.frames.shape[1:]), dtype=np.float32)
        for b, t in enumerate(index):
            k = int(t)
            for slot in range(frames - 1, -1, -1):
                out[b, slot] = self.frames[k]
                if not self.first[k]:
                    k -= 1
        out /= 255.0
        return out


def concatenate(recordings: list[Recording]) -> Recording:
    """One recording of several, in order, their episodes renumbered to stay apart."""
    parts, offset = [], 0
    for rec in recordings:
        parts.append(replace(rec, episode=rec.episode + offset))
        offset += int(rec.episode.max()) + 1 if len(rec) else 0
    return Recording(
        **{f.name: np.concatenate([getattr(r, f.name) for r in parts]) for f in fields(Recording)}
    )


def record(
    env: OffRoadNavEnv,
    act: Act,
    steps: int,
    seed: int,
    progress: Callable[[int], None] | None = None,
    max_episode_steps: int = 300,
) -> Recording:
    """Drive ``act`` for ``steps`` steps; episode ``e`` resets with seed ``seed + e`` and
    ends on a termination or after ``max_episode_steps``."""
    cols: dict[str, list[Any]] = {f.name: [] for f in fields(Recording)}
    episode, left = 0, 0
    obs: dict[str, np.ndarray] = {}
    for _ in range(steps):
        if left == 0:
            obs, _ = env.reset(seed=seed + episode)
            left, is_first = max_episode_steps, True
        state = env.robot.state()
        cols["frames"].append(np.rint(obs["image"][-1] * 255).astype(np.uint8))
        cols["first"].append(is_first)
        cols["poses"].append((state.x, state.y, state.yaw))
        cols["episode"].append(episode)
        action = np.asarray(act(obs), dtype=np.float32).reshape(1)
        obs, _, terminated, _, info = env.step(action)
        cols["actions"].append(float(action[0]))
        cols["labels"].append(info["label"])
        cols["true_class"].append(info["true_class"])
        cols["rms"].append(info["rms"])
        left -= 1
        is_first = False
        if terminated or left == 0:
            episode, left = episode + 1, 0
        if progress is not None:
            progress(1)
    dtypes = {
        "frames": np.uint8,
        "first": bool,
        "actions": np.float32,
        "labels": np.int8,
        "true_class": np.int8,
        "rms": np.float32,
        "poses": np.float32,
        "episode": np.int32,
    }
    return Recording(**{k: np.asarray(v, dtype=dtypes[k]) for k, v in cols.items()})


def terrain_samples(rec: Recording, horizon: int) -> np.ndarray:
    """Steps t whose next ``horizon`` steps (t .. t + H - 1) lie in t's episode: the states
    a sample (s_t, a_t..a_{t+H-1}, y_{t+1}..y_{t+H}) can start from. A collision ends an
    episode, so it is always the last label of a window that contains it."""
    n = len(rec)
    if n < horizon:
        return np.zeros(0, dtype=np.int64)
    t = np.arange(n - horizon + 1)
    same = rec.episode[t + horizon - 1] == rec.episode[t]
    return t[same]


def windows(rec: Recording, starts: np.ndarray, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """The actions ``(B, H)`` and labels ``(B, H)`` of the windows starting at ``starts``."""
    idx = np.asarray(starts)[:, None] + np.arange(horizon)[None, :]
    return rec.actions[idx], rec.labels[idx].astype(np.int64)


def split_episodes(rec: Recording, held_out: float) -> tuple[np.ndarray, np.ndarray]:
    """Boolean step masks (fit, held out): the last ``held_out`` share of the episodes
    (each on its own terrain) are held out, at least one when there are two or more."""
    episodes = np.unique(rec.episode)
    k = min(len(episodes) - 1, max(1, round(held_out * len(episodes)))) if len(episodes) > 1 else 0
    held = np.isin(rec.episode, episodes[len(episodes) - k :]) if k else np.zeros(len(rec), bool)
    return ~held, held


def relative_goal(pose: np.ndarray, target: np.ndarray, goal_range: float) -> np.ndarray:
    """Targets ``(B, 2)`` (x, y) in the frames of poses ``(B, 3)``, over ``goal_range``, the
    length clipped to 1: what :meth:`OffRoadNavEnv.goal_vector` observes."""
    dx, dy = target[:, 0] - pose[:, 0], target[:, 1] - pose[:, 1]
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    v = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1) / goal_range
    n = np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1.0)
    return (v / n).astype(np.float32)


def hindsight_goals(
    rec: Recording, starts: np.ndarray, bound: int, rng: np.random.Generator
) -> np.ndarray:
    """Sec. III-D: for each sample step t, a future step t + j, j uniform in 1 .. ``bound``
    and within t's episode, whose position becomes the goal. Returns the goal steps
    (indices into ``rec``); a sample whose episode ends right after t gets t + 1 when that
    is still its episode's, else t itself is dropped by the caller (``goal > start``)."""
    starts = np.asarray(starts)
    last = _episode_last(rec)[starts]
    reach = np.minimum(bound, last - starts)
    j = np.where(reach >= 1, 1 + np.floor(rng.random(len(starts)) * np.maximum(reach, 1)), 0)
    return (starts + j.astype(np.int64)).astype(np.int64)


def final_goals(rec: Recording, starts: np.ndarray) -> np.ndarray:
    """The ablation: each sample's goal is the last step of its trajectory (the original
    end-of-trajectory goal, however far)."""
    return _episode_last(rec)[np.asarray(starts)].astype(np.int64)


def _episode_last(rec: Recording) -> np.ndarray:
    """For every step, the index of its episode's last step."""
    n = len(rec)
    ends = np.flatnonzero(np.r_[rec.episode[1:] != rec.episode[:-1], True])
    return np.repeat(ends, np.diff(np.r_[-1, ends]))[:n]
