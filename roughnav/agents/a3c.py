"""Asynchronous advantage actor-critic (A3C, Mnih et al. 2016) for a recurrent policy.

No maintained library ships A3C with an LSTM for PyTorch, so it is written here, small and
generic: any ``torch.nn.Module`` that satisfies :class:`RecurrentActorCritic` (logits over a
discrete action set, a state value, and a recurrent state it carries between steps) learns on
any gymnasium env with a discrete action space.

The learner is the paper's (Zhang et al., eqs. 1-3, after Mnih et al.):

- each worker owns a copy of the model and its own environment, copies the shared weights,
  acts for up to ``t_max`` steps (or to the end of the episode), and computes for every step
  of that segment the n-step return ``R_t = sum_i gamma^i r_{t+i} + gamma^n V(s_{t+n})``
  (eq. 2; ``V = 0`` after a terminal state, the critic's estimate after a time-out) and the
  advantage ``A_t = R_t - V(s_t)``;
- the loss ``sum_t -log pi(a_t|s_t) A_t - zeta H(pi(.|s_t)) + c_v (R_t - V(s_t))^2 / 2``
  whose gradient is eq. 1's policy step (advantage held constant) and eq. 3's value step;
- the worker's gradients are applied to the *shared* weights with an RMSprop whose statistics
  are shared too (Mnih et al.'s "shared RMSProp"), without a lock (Hogwild), and the recurrent
  state is carried into the next segment with its gradient cut (truncated BPTT).

Workers are real processes (``torch.multiprocessing``, spawned, each dying with its parent) on a
model in shared memory. ``workers=0`` runs one worker synchronously in this process instead:
the same code, reproducible for a seed, for tests and debugging.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing as mp
import os
import queue
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol, Self

import numpy as np
import torch
from torch import nn

from roughnav.processes import die_with_parent

State = Any
"""A recurrent policy's state: whatever its :meth:`RecurrentActorCritic.initial_state` gives."""


class RecurrentActorCritic(Protocol):
    """What the learner needs of a model (an ``nn.Module``)."""

    def initial_state(self) -> State:
        """The recurrent state at the start of an episode."""

    def step(self, obs: Any, state: State) -> tuple[torch.Tensor, torch.Tensor, State]:
        """One step: ``(logits [n_actions], value [], next state)`` for a raw env observation."""


def unroll(model: Any, observations: list[Any], state: State) -> tuple[torch.Tensor, torch.Tensor]:
    """``(logits [T, n_actions], values [T])`` of ``model`` over a segment's observations from
    ``state``, with gradients: the model's own batched ``unroll`` where it has one (the same
    numbers, the conv layers run once over the segment instead of once a step), else
    :meth:`RecurrentActorCritic.step` after step."""
    if hasattr(model, "unroll"):
        return model.unroll(observations, state)
    logits, values = [], []
    for obs in observations:
        step_logits, value, state = model.step(obs, state)
        logits.append(step_logits)
        values.append(value.reshape(()))
    return torch.stack(logits), torch.stack(values)


def detach_state(state: State) -> State:
    """``state`` with every tensor in it cut from the graph (truncated BPTT)."""
    if isinstance(state, torch.Tensor):
        return state.detach()
    if isinstance(state, tuple | list):
        return type(state)(detach_state(s) for s in state)
    return state


@dataclass(frozen=True)
class A3CSettings:
    """The learner's hyperparameters (defaults: the paper's, Sec. III-B, where it states them)."""

    gamma: float = 0.99
    """Gamma, the discount of eq. 2."""
    t_max: int = 60
    """Steps per update (or fewer, when the episode ends first)."""
    entropy_coef: float = 0.01
    """Zeta, the weight of the entropy term of eq. 1."""
    value_coef: float = 0.5
    """Weight of the value loss beside the policy loss (unstated; 0.5 as in common A3C code,
    e.g. ikostrikov/pytorch-a3c)."""
    learning_rate: float = 1e-4
    """RMSprop's learning rate."""
    rms_alpha: float = 0.99
    """RMSprop's decay of its squared-gradient average (unstated; Mnih et al.: 0.99)."""
    rms_eps: float = 0.1
    """RMSprop's epsilon (unstated; Mnih et al.: 0.1)."""
    max_grad_norm: float = 40.0
    """Each worker's gradient norm is clipped to this (unstated; common A3C practice)."""
    gae_lambda: float = 1.0
    """Lambda of the policy step's advantage, generalised advantage estimation (Schulman et
    al. 2016) within the segment; 1.0 is eq. 2's ``R_t - V(s_t)`` exactly. The value step's
    target stays eq. 2's return at every lambda."""

    def __post_init__(self) -> None:
        checks = {
            "gamma": 0.0 < self.gamma <= 1.0,
            "t_max": self.t_max >= 1,
            "entropy_coef": self.entropy_coef >= 0.0,
            "value_coef": self.value_coef > 0.0,
            "learning_rate": self.learning_rate > 0.0,
            "rms_alpha": 0.0 < self.rms_alpha < 1.0,
            "rms_eps": self.rms_eps > 0.0,
            "max_grad_norm": self.max_grad_norm > 0.0,
            "gae_lambda": 0.0 <= self.gae_lambda <= 1.0,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not ok or (isinstance(value, float) and not math.isfinite(value)):
                raise ValueError(f"A3CSettings.{name}: {value!r} is out of range")


# --- the loss (eqs. 1-3) ----------------------------------------------------------------------


@dataclass
class Segment:
    """One worker's ``t_max`` (or fewer) steps: what the loss needs, in step order."""

    log_probs: list[torch.Tensor]
    entropies: list[torch.Tensor]
    values: list[torch.Tensor]
    rewards: list[float]
    bootstrap: float
    """V(s_{t+n}) after the last step: 0 after a terminal state."""


def n_step_returns(rewards: list[float], bootstrap: float, gamma: float) -> list[float]:
    """Eq. 2's return for every step of a segment: ``R_t = r_t + gamma R_{t+1}``, seeded with
    the bootstrap value after the last step."""
    out, ret = [], bootstrap
    for r in reversed(rewards):
        ret = r + gamma * ret
        out.append(ret)
    return out[::-1]


def gae_advantages(
    rewards: list[float], values: list[float], bootstrap: float, gamma: float, lam: float
) -> list[float]:
    """Generalised advantage estimates of a segment: ``A_t = sum_k (gamma lam)^k delta_{t+k}``
    with ``delta_t = r_t + gamma V(s_{t+1}) - V(s_t)`` and ``V(s_T)`` the bootstrap; at
    ``lam = 1`` they are eq. 2's ``R_t - V(s_t)``."""
    out, running = [], 0.0
    following = bootstrap
    for r, v in zip(reversed(rewards), reversed(values), strict=True):
        running = r + gamma * following - v + gamma * lam * running
        out.append(running)
        following = v
    return out[::-1]


def a3c_loss(segment: Segment, settings: A3CSettings) -> tuple[torch.Tensor, dict[str, float]]:
    """The segment's loss and its parts (policy, value, entropy, summed over the steps)."""
    returns = torch.tensor(n_step_returns(segment.rewards, segment.bootstrap, settings.gamma))
    values = torch.stack(segment.values)
    log_probs = torch.stack(segment.log_probs)
    entropies = torch.stack(segment.entropies)
    advantages = returns - values
    if settings.gae_lambda == 1.0:
        policy_advantages = advantages.detach()
    else:
        policy_advantages = torch.tensor(
            gae_advantages(
                segment.rewards,
                values.detach().tolist(),
                segment.bootstrap,
                settings.gamma,
                settings.gae_lambda,
            )
        )
    policy = -(log_probs * policy_advantages).sum()
    entropy = entropies.sum()
    value = 0.5 * advantages.pow(2).sum()
    loss = policy - settings.entropy_coef * entropy + settings.value_coef * value
    parts = {
        "policy_loss": policy.item(),
        "value_loss": value.item(),
        "entropy": entropy.item(),
    }
    return loss, parts


@dataclass
class Rollout:
    """What a worker did in one segment, for :func:`evaluate_rollout`: the recurrent state it
    started from, the observations it acted on, its actions and rewards, and the bootstrap
    value after the last step (0 after a terminal state)."""

    state: State
    observations: list[Any]
    actions: list[int]
    rewards: list[float]
    bootstrap: float


def evaluate_rollout(model: Any, rollout: Rollout) -> Segment:
    """The segment's log-probabilities of the actions taken, entropies and values, computed
    again with gradients from the state the segment started in (the same weights acted:
    a worker copies the shared weights only between segments)."""
    logits, values = unroll(model, rollout.observations, rollout.state)
    log_p = torch.log_softmax(logits, dim=-1)
    taken = torch.as_tensor(rollout.actions)
    return Segment(
        list(log_p[torch.arange(len(rollout.actions)), taken]),
        list(-(log_p.exp() * log_p).sum(dim=-1)),
        list(values),
        rollout.rewards,
        rollout.bootstrap,
    )


# --- the shared optimiser ---------------------------------------------------------------------


class SharedRMSprop(torch.optim.RMSprop):
    """RMSprop whose statistics live in shared memory, so every worker process updates the
    same running average of squared gradients (Mnih et al.'s shared RMSProp)."""

    def __init__(self, params: Any, lr: float, alpha: float, eps: float) -> None:
        super().__init__(params, lr=lr, alpha=alpha, eps=eps, foreach=False)
        for group in self.param_groups:
            for p in group["params"]:
                state = self.state[p]
                state["step"] = torch.zeros(())
                state["square_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)

    def share_memory(self) -> Self:
        for group in self.param_groups:
            for p in group["params"]:
                for value in self.state[p].values():
                    if isinstance(value, torch.Tensor):
                        value.share_memory_()
        return self


# --- a worker ---------------------------------------------------------------------------------


EnvFactory = Callable[[int], Any]
"""``make_env(rank)``: a fresh gymnasium env for worker ``rank`` (a module-level function, or a
picklable callable, so that spawned workers can build it)."""
ModelFactory = Callable[[], nn.Module]
"""``make_model()``: a fresh model (module-level, picklable as above)."""


@dataclass
class _Shared:
    """What the workers share: the model, the optimiser, the step counter and the stop flag."""

    model: nn.Module
    optimizer: SharedRMSprop
    steps: Any  # a multiprocessing Value('q'): env steps, all workers
    updates: Any  # a multiprocessing Array('q', workers): updates applied, per worker
    seconds: Any  # a multiprocessing Array('d', 3 * workers): env, acting, learning, per worker


def _sample(logits: torch.Tensor, generator: torch.Generator) -> int:
    probs = torch.softmax(logits.detach(), dim=-1)
    return int(torch.multinomial(probs, 1, generator=generator).item())


class Worker:
    """One actor-learner: its env, its model copy, its episode bookkeeping."""

    def __init__(
        self,
        rank: int,
        shared: _Shared,
        make_env: EnvFactory,
        make_model: ModelFactory,
        settings: A3CSettings,
        seed: int,
        total_steps: int,
        report: Callable[[dict[str, Any]], None],
    ) -> None:
        self.rank, self.shared, self.settings = rank, shared, settings
        self.total_steps, self.report = total_steps, report
        self.env = make_env(rank)
        self.env.action_space.seed(seed + rank)
        self.model = make_model()
        self.generator = torch.Generator().manual_seed(seed * 1_000 + rank)
        self.obs, _ = self.env.reset(seed=seed * 1_000 + rank)
        self.state = self.model.initial_state()
        self.episode_return, self.episode_length, self.episodes = 0.0, 0, 0
        self.env_seconds = 0.0

    def rollout(self) -> Rollout:
        """Act for up to ``t_max`` steps from where the last segment stopped, sampling from
        the policy without a graph."""
        out = Rollout(self.state, [], [], [], 0.0)
        for _ in range(self.settings.t_max):
            with torch.no_grad():
                logits, _, self.state = self.model.step(self.obs, self.state)
            action = _sample(logits, self.generator)
            t0 = time.perf_counter()
            obs, reward, terminated, truncated, info = self.env.step(action)
            self.env_seconds += time.perf_counter() - t0
            out.observations.append(self.obs)
            out.actions.append(action)
            out.rewards.append(float(reward))
            self.episode_return += float(reward)
            self.episode_length += 1
            self.obs = obs
            if terminated or truncated:
                if truncated and not terminated:  # a time-out: the state still has a value
                    with torch.no_grad():
                        _, after, _ = self.model.step(obs, self.state)
                    out.bootstrap = float(after)
                self._end_episode(info, terminated, len(out.rewards))
                return out
        with torch.no_grad():
            _, after, _ = self.model.step(self.obs, self.state)
        out.bootstrap = float(after)
        self.state = detach_state(self.state)
        return out

    def _end_episode(self, info: Mapping[str, Any], terminated: bool, pending: int) -> None:
        """Report the episode that just ended (``pending``: its steps in the current segment,
        not yet added to the shared count) and start the next one."""
        row = {
            "worker": self.rank,
            "episode": self.episodes,
            "return": self.episode_return,
            "length": self.episode_length,
            "terminated": bool(terminated),
            "timestep": int(self.shared.steps.value) + pending,
        }
        for key, value in info.items():
            if isinstance(value, bool | int | float | str | np.bool_ | np.number):
                row[key] = value.item() if isinstance(value, np.generic) else value
        self.report(row)
        self.episodes += 1
        self.episode_return, self.episode_length = 0.0, 0
        t0 = time.perf_counter()
        self.obs, _ = self.env.reset()
        self.env_seconds += time.perf_counter() - t0
        self.state = self.model.initial_state()

    def update(self) -> dict[str, float]:
        """Copy the shared weights, act for one segment, apply its gradient to the shared
        weights; the time goes to the env (steps and resets), to acting (the forward passes
        that choose actions) and to learning (the segment's batched forward pass with
        gradients, the backward pass and the update)."""
        self.model.load_state_dict(self.shared.model.state_dict())
        t0 = time.perf_counter()
        self.env_seconds = 0.0
        rollout = self.rollout()
        t1 = time.perf_counter()
        seg = evaluate_rollout(self.model, rollout)
        loss, parts = a3c_loss(seg, self.settings)
        self.model.zero_grad(set_to_none=True)
        loss.backward()
        nn.utils.clip_grad_norm_(self.model.parameters(), self.settings.max_grad_norm)
        for local, shared in zip(self.model.parameters(), self.shared.model.parameters(),
                                 strict=True):  # fmt: skip
            shared.grad = None if local.grad is None else local.grad.clone()
        self.shared.optimizer.step()
        with self.shared.steps.get_lock():
            self.shared.steps.value += len(seg.rewards)
        with self.shared.updates.get_lock():
            self.shared.updates[self.rank] += 1
        t2 = time.perf_counter()
        self.shared.seconds[3 * self.rank] += self.env_seconds
        self.shared.seconds[3 * self.rank + 1] += t1 - t0 - self.env_seconds
        self.shared.seconds[3 * self.rank + 2] += t2 - t1
        return parts

    def run(self) -> None:
        while self.shared.steps.value < self.total_steps:
            self.update()
        self.env.close()


def _worker_main(
    rank: int,
    parent: int,
    shared: _Shared,
    make_env: EnvFactory,
    make_model: ModelFactory,
    settings: A3CSettings,
    seed: int,
    total_steps: int,
    episodes: Any,
) -> None:
    """A worker process: one torch thread, dies with the trainer that started it."""
    die_with_parent(parent)
    torch.set_num_threads(1)
    Worker(rank, shared, make_env, make_model, settings, seed, total_steps, episodes.put).run()


# --- training ---------------------------------------------------------------------------------


@dataclass
class A3CResult:
    """What :func:`train` returns: the trained shared model and every finished episode."""

    model: nn.Module
    episodes: list[dict[str, Any]]
    steps: int
    updates: list[int]
    """Updates each worker applied to the shared weights."""
    seconds: list[dict[str, float]]
    """Per worker, its time in the env (``env_s``: steps and resets), choosing actions
    (``act_s``) and learning (``learn_s``: the segment's batched forward pass with gradients,
    the backward pass and the update)."""
    wall_seconds: float
    workers: int


def train(
    make_env: EnvFactory,
    make_model: ModelFactory,
    total_steps: int,
    *,
    settings: A3CSettings | None = None,
    workers: int = 2,
    seed: int = 0,
    progress: Callable[[int], None] | None = None,
) -> A3CResult:
    """Train ``make_model()`` with A3C for ``total_steps`` env steps over ``workers`` processes
    (``0``: one worker, synchronously, in this process); ``progress(n)`` hears of the steps.

    Each worker seeds its env and its action sampling from ``seed`` and its rank. With
    ``workers >= 1`` the interleaving of the workers' updates is the scheduler's, so runs are
    not bit-reproducible (as in the paper); with ``workers=0`` they are.
    """
    if workers < 0:
        raise ValueError(f"workers must be >= 0, got {workers}")
    if total_steps < 1:
        raise ValueError(f"total_steps must be >= 1, got {total_steps}")
    settings = settings or A3CSettings()
    torch.manual_seed(seed)
    model = make_model()
    model.share_memory()
    optimizer = SharedRMSprop(
        model.parameters(), settings.learning_rate, settings.rms_alpha, settings.rms_eps
    ).share_memory()
    ctx = mp.get_context("spawn")
    n = max(1, workers)
    shared = _Shared(model, optimizer, ctx.Value("q", 0), ctx.Array("q", n), ctx.Array("d", 3 * n))
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    reported = 0

    def tick() -> None:
        nonlocal reported
        now = int(shared.steps.value)
        if progress is not None and now > reported:
            progress(now - reported)
        reported = now

    if workers == 0:
        worker = Worker(0, shared, make_env, make_model, settings, seed, total_steps, rows.append)
        while shared.steps.value < total_steps:
            worker.update()
            tick()
        worker.env.close()
    else:
        episodes = ctx.Queue()
        procs = [
            ctx.Process(
                target=_worker_main,
                args=(
                    rank,
                    os.getpid(),
                    shared,
                    make_env,
                    make_model,
                    settings,
                    seed,
                    total_steps,
                    episodes,
                ),
                daemon=False,
            )
            for rank in range(workers)
        ]
        for p in procs:
            p.start()
        try:
            while any(p.is_alive() for p in procs) or not episodes.empty():
                with contextlib.suppress(queue.Empty):
                    rows.append(episodes.get(timeout=0.5))
                tick()
        finally:
            for p in procs:
                p.join(timeout=5.0)
                if p.is_alive():
                    p.terminate()
        failed = [p.exitcode for p in procs if p.exitcode]
        if failed:
            raise RuntimeError(f"A3C workers exited with codes {failed}")
    tick()
    rows.sort(key=lambda r: (r["timestep"], r["worker"]))
    seconds = list(shared.seconds)
    split = [{"env_s": seconds[3 * r], "act_s": seconds[3 * r + 1], "learn_s": seconds[3 * r + 2]}
             for r in range(n)]  # fmt: skip
    return A3CResult(model, rows, int(shared.steps.value), list(shared.updates), split,
                     time.perf_counter() - t0, workers)  # fmt: skip


# --- the trained policy -----------------------------------------------------------------------


class A3CPolicy:
    """A trained recurrent actor-critic as a :class:`roughnav.agents.policy.Policy`: greedy
    over its logits (``sample=True``: draws from them), its state reset every episode.

    ``factory`` names the model's constructor (``"module:function"``) and ``kwargs`` its
    arguments, so that :meth:`load` rebuilds it.
    """

    def __init__(
        self,
        model: nn.Module,
        factory: str,
        kwargs: Mapping[str, Any] | None = None,
        sample: bool = False,
        seed: int = 0,
    ) -> None:
        self.model, self.factory, self.kwargs = model, factory, dict(kwargs or {})
        self.sample = sample
        self.generator = torch.Generator().manual_seed(seed)
        self.state = model.initial_state()
        self.probabilities: np.ndarray | None = None
        """The action distribution of the last :meth:`act` (None before the first)."""

    def reset(self) -> None:
        self.state = self.model.initial_state()

    def act(self, obs: Any) -> int:
        with torch.no_grad():
            logits, _, self.state = self.model.step(obs, self.state)
            self.probabilities = torch.softmax(logits, dim=-1).numpy()
        return _sample(logits, self.generator) if self.sample else int(logits.argmax())

    def save(self, path: Path) -> None:
        torch.save(
            {"factory": self.factory, "kwargs": self.kwargs, "state_dict": self.model.state_dict()},
            path,
        )

    @classmethod
    def load(cls, path: Path) -> Self:
        import importlib  # only here: resolving the saved factory

        saved = torch.load(path, map_location="cpu", weights_only=True)
        module, name = saved["factory"].split(":")
        model = getattr(importlib.import_module(module), name)(**saved["kwargs"])
        model.load_state_dict(saved["state_dict"])
        model.eval()
        return cls(model, saved["factory"], saved["kwargs"])


def settings_dict(settings: A3CSettings) -> dict[str, Any]:
    """The settings as JSON holds them."""
    return asdict(settings)
