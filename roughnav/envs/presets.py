"""The generic registered envs, each a short composition of parts.

Paper presets live beside their paper's reward (e.g. :mod:`roughnav.envs.mapless`).
Registration names these functions by string, so importing roughnav does not import PyBullet.
Each function returns a :class:`~roughnav.envs.flat.FlatNavEnv`; its docstring documents
that env, Gymnasium-style.
"""

from __future__ import annotations

import functools
from typing import Any

from roughnav.envs.base import GoalTask, PhysicsSpec
from roughnav.envs.flat import FlatNavEnv
from roughnav.sim.arenas import ArenaSpec
from roughnav.sim.robots import DiffDrive, Husky
from roughnav.sim.sensors import Lidar2D


def flat_lidar_nav(**overrides: Any) -> FlatNavEnv:
    """TurtleBot3-like kinematic diff drive, 6x6 m random arena, 24-beam 360 degree lidar.

    Returns a :class:`~roughnav.envs.flat.FlatNavEnv` of these parts (``roughnav/FlatLidarNav-v0``);
    ``overrides`` replace any of FlatNavEnv's arguments. The sections describe the defaults.

    ## Description
    A kinematic differential-drive disc (TurtleBot3 Burger footprint, radius 0.105 m) starts
    at a random free pose in a walled 6 x 6 m arena with six random boxes, cylinders and
    spheres (0.3-0.8 m across) and must reach a random goal without touching an obstacle or
    a wall. It sees a 24-beam 360 degree lidar (3.5 m range) and the goal in polar
    coordinates. The kinematic robot needs no physics substeps: 10 Hz, one step per 0.1 s.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``, clipped to [-1, 1] and mapped affinely onto the robot's
    command range (:class:`~roughnav.envs.actions.ContinuousAffine`), held for 0.1 s:

    | Index | Action | Unit | Range |
    |---|---|---|---|
    | 0 | forward speed v = 0.5 a0 | m/s | [-0.5, 0.5] |
    | 1 | yaw rate omega = 1.5 a1 (counter-clockwise positive) | rad/s | [-1.5, 1.5] |

    ## Observation Space
    ``Box((28,), float32)``. Beam angles are in the robot frame, counter-clockwise from
    straight ahead; a range is clipped to the lidar's [0.12, 3.5] m (a beam that hits
    nothing reads 3.5 m), so its normalised value is in [0.12 / 3.5, 1]. The space's bounds
    are [0, 1] for the ranges and the distance, [-1, 1] for the rest.

    | Index | Observation | Unit | Range |
    |---|---|---|---|
    | 0 | beam 0 range, at -180°, straight back | m / 3.5 m | [0.034, 1] |
    | 1 | beam 1 range, at -165° | m / 3.5 m | [0.034, 1] |
    | 2 | beam 2 range, at -150° | m / 3.5 m | [0.034, 1] |
    | 3 | beam 3 range, at -135° | m / 3.5 m | [0.034, 1] |
    | 4 | beam 4 range, at -120° | m / 3.5 m | [0.034, 1] |
    | 5 | beam 5 range, at -105° | m / 3.5 m | [0.034, 1] |
    | 6 | beam 6 range, at -90°, right | m / 3.5 m | [0.034, 1] |
    | 7 | beam 7 range, at -75° | m / 3.5 m | [0.034, 1] |
    | 8 | beam 8 range, at -60° | m / 3.5 m | [0.034, 1] |
    | 9 | beam 9 range, at -45° | m / 3.5 m | [0.034, 1] |
    | 10 | beam 10 range, at -30° | m / 3.5 m | [0.034, 1] |
    | 11 | beam 11 range, at -15° | m / 3.5 m | [0.034, 1] |
    | 12 | beam 12 range, at 0°, straight ahead | m / 3.5 m | [0.034, 1] |
    | 13 | beam 13 range, at +15° | m / 3.5 m | [0.034, 1] |
    | 14 | beam 14 range, at +30° | m / 3.5 m | [0.034, 1] |
    | 15 | beam 15 range, at +45° | m / 3.5 m | [0.034, 1] |
    | 16 | beam 16 range, at +60° | m / 3.5 m | [0.034, 1] |
    | 17 | beam 17 range, at +75° | m / 3.5 m | [0.034, 1] |
    | 18 | beam 18 range, at +90°, left | m / 3.5 m | [0.034, 1] |
    | 19 | beam 19 range, at +105° | m / 3.5 m | [0.034, 1] |
    | 20 | beam 20 range, at +120° | m / 3.5 m | [0.034, 1] |
    | 21 | beam 21 range, at +135° | m / 3.5 m | [0.034, 1] |
    | 22 | beam 22 range, at +150° | m / 3.5 m | [0.034, 1] |
    | 23 | beam 23 range, at +165° | m / 3.5 m | [0.034, 1] |
    | 24 | goal distance / 8.49 m (the arena's diagonal), clipped | m / 8.49 m | [0, 1] |
    | 25 | goal bearing in the robot frame (left positive) / pi | rad / pi | (-1, 1] |
    | 26 | previous action a0 (0 after a reset) | 1 | [-1, 1] |
    | 27 | previous action a1 (0 after a reset) | 1 | [-1, 1] |

    ## Rewards
    :class:`~roughnav.envs.rewards.ProgressReward` (Tai et al., IROS 2017, Eq. 3, with a
    time cost); each term is in ``info`` as ``reward_<term>`` and they sum to the reward:

    * ``goal``: +100 in the step that reaches the goal;
    * ``collision``: -100 in a colliding step (not also reaching the goal);
    * ``progress``: 10 (d_prev - d) otherwise, d the goal distance (m) after the step;
    * ``time``: -0.05 otherwise.

    ## Starting State
    The arena is redrawn from the episode's generator at every reset. The start is a
    uniformly drawn point at least 0.355 m (the radius plus ``start_clearance`` 0.25 m) from
    every obstacle and wall, the heading uniform in [-pi, pi); the goal is such a point at
    least 1 m from the start. The previous action is 0.

    ## Episode End
    Terminated when the robot's centre comes within 0.3 m of the goal (``is_success``), or
    its footprint closer than 0.02 m to an obstacle or a wall (``collision``); the kinematic
    robot cannot flip and the stuck check is off. Truncated after 500 steps (the
    registration's ``max_episode_steps``). ``info`` also has ``flipped``, ``stuck``,
    ``distance`` (m) and ``goals_reached``.

    ## Arguments
    ``gym.make("roughnav/FlatLidarNav-v0", **overrides)`` takes any argument of
    :class:`~roughnav.envs.flat.FlatNavEnv`: ``arena``, ``robot``, ``lidar`` (its
    ``n_beams`` sets the observation's length), ``task``, ``physics``,
    ``new_layout_each_episode``, ``layout_seed``, ``start_clearance``, ``distance_scale``,
    ``action_map``, ``render_mode`` (``"rgb_array"`` or ``"human"``).
    """
    parts: dict[str, Any] = {
        "arena": ArenaSpec(size_x=6.0, size_y=6.0, n_obstacles=6, size_range=(0.3, 0.8)),
        "robot": functools.partial(DiffDrive, v_max=0.5, omega_max=1.5),
        "lidar": functools.partial(Lidar2D, n_beams=24, max_range=3.5),
        # the kinematic robot needs no physics substeps: one step per 0.1 s control period
        "physics": PhysicsSpec(physics_hz=10.0, substeps=1),
    }
    return FlatNavEnv(**{**parts, **overrides})


def husky_lidar_nav(**overrides: Any) -> FlatNavEnv:
    """Clearpath Husky with wheel-ground contact (skid-steer), 10x10 m arena, 20-beam lidar.

    Returns a :class:`~roughnav.envs.flat.FlatNavEnv` of these parts
    (``roughnav/HuskyLidarNav-v0``); ``overrides`` replace any of FlatNavEnv's arguments. The
    sections describe the defaults.

    ## Description
    A Clearpath Husky (URDF, four velocity-controlled wheels that skid and slip under
    PyBullet contact) starts at a random free pose in a walled 10 x 10 m arena with eight
    random boxes, cylinders and spheres (0.4-1.2 m across) and must reach a random goal. It
    sees a 20-beam 360 degree lidar (10 m range, 0.45 m high) and the goal in polar
    coordinates. Physics at 120 Hz, six substeps: one action per 0.05 s.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``, clipped to [-1, 1] and mapped affinely onto the robot's
    command range (:class:`~roughnav.envs.actions.ContinuousAffine`), held for 0.05 s:

    | Index | Action | Unit | Range |
    |---|---|---|---|
    | 0 | commanded forward speed v = a0 | m/s | [-1, 1] |
    | 1 | commanded yaw rate omega = a1 (counter-clockwise positive) | rad/s | [-1, 1] |

    ## Observation Space
    ``Box((24,), float32)``. Beam angles are in the robot frame, counter-clockwise from
    straight ahead; a range is clipped to the lidar's [0.12, 10] m (a beam that hits nothing
    reads 10 m), so its normalised value is in [0.012, 1]. The space's bounds are [0, 1] for
    the ranges and the distance, [-1, 1] for the rest.

    | Index | Observation | Unit | Range |
    |---|---|---|---|
    | 0 | beam 0 range, at -180°, straight back | m / 10 m | [0.012, 1] |
    | 1 | beam 1 range, at -162° | m / 10 m | [0.012, 1] |
    | 2 | beam 2 range, at -144° | m / 10 m | [0.012, 1] |
    | 3 | beam 3 range, at -126° | m / 10 m | [0.012, 1] |
    | 4 | beam 4 range, at -108° | m / 10 m | [0.012, 1] |
    | 5 | beam 5 range, at -90°, right | m / 10 m | [0.012, 1] |
    | 6 | beam 6 range, at -72° | m / 10 m | [0.012, 1] |
    | 7 | beam 7 range, at -54° | m / 10 m | [0.012, 1] |
    | 8 | beam 8 range, at -36° | m / 10 m | [0.012, 1] |
    | 9 | beam 9 range, at -18° | m / 10 m | [0.012, 1] |
    | 10 | beam 10 range, at 0°, straight ahead | m / 10 m | [0.012, 1] |
    | 11 | beam 11 range, at +18° | m / 10 m | [0.012, 1] |
    | 12 | beam 12 range, at +36° | m / 10 m | [0.012, 1] |
    | 13 | beam 13 range, at +54° | m / 10 m | [0.012, 1] |
    | 14 | beam 14 range, at +72° | m / 10 m | [0.012, 1] |
    | 15 | beam 15 range, at +90°, left | m / 10 m | [0.012, 1] |
    | 16 | beam 16 range, at +108° | m / 10 m | [0.012, 1] |
    | 17 | beam 17 range, at +126° | m / 10 m | [0.012, 1] |
    | 18 | beam 18 range, at +144° | m / 10 m | [0.012, 1] |
    | 19 | beam 19 range, at +162° | m / 10 m | [0.012, 1] |
    | 20 | goal distance / 14.14 m (the arena's diagonal), clipped | m / 14.14 m | [0, 1] |
    | 21 | goal bearing in the robot frame (left positive) / pi | rad / pi | (-1, 1] |
    | 22 | previous action a0 (0 after a reset) | 1 | [-1, 1] |
    | 23 | previous action a1 (0 after a reset) | 1 | [-1, 1] |

    ## Rewards
    :class:`~roughnav.envs.rewards.ProgressReward` (Tai et al., IROS 2017, Eq. 3, with a
    time cost); each term is in ``info`` as ``reward_<term>`` and they sum to the reward:

    * ``goal``: +100 in the step that reaches the goal;
    * ``collision``: -100 in a colliding or flipping step (not also reaching the goal);
    * ``progress``: 10 (d_prev - d) otherwise, d the goal distance (m) after the step;
    * ``time``: -0.05 otherwise.

    ## Starting State
    The arena is redrawn from the episode's generator at every reset. The start is a
    uniformly drawn point at least 0.85 m (the Husky's 0.6 m footprint radius plus
    ``start_clearance`` 0.25 m) from every obstacle and wall, the heading uniform in
    [-pi, pi), the robot at rest on the ground; the goal is such a point at least 2 m from
    the start. The previous action is 0.

    ## Episode End
    Terminated when the robot's centre comes within 0.5 m of the goal (``is_success``), its
    footprint circle closer than 0.05 m to an obstacle or a wall (``collision``), its body
    tilted more than 75 degrees (``flipped``), or when it moved less than 0.05 m over the
    last 60 steps (``stuck``). Truncated after 500 steps (the registration's
    ``max_episode_steps``). ``info`` also has ``distance`` (m) and ``goals_reached``.

    ## Arguments
    ``gym.make("roughnav/HuskyLidarNav-v0", **overrides)`` takes any argument of
    :class:`~roughnav.envs.flat.FlatNavEnv`: ``arena``, ``robot``, ``lidar`` (its
    ``n_beams`` sets the observation's length), ``task``, ``physics``,
    ``new_layout_each_episode``, ``layout_seed``, ``start_clearance``, ``distance_scale``,
    ``action_map``, ``render_mode`` (``"rgb_array"`` or ``"human"``).
    """
    parts: dict[str, Any] = {
        "arena": ArenaSpec(size_x=10.0, size_y=10.0, n_obstacles=8, size_range=(0.4, 1.2)),
        "robot": functools.partial(Husky, v_max=1.0, omega_max=1.0),
        "lidar": functools.partial(Lidar2D, n_beams=20, max_range=10.0, height=0.45),
        "task": GoalTask(
            goal_radius=0.5, min_goal_distance=2.0, collision_margin=0.05, stuck_steps=60
        ),
        # 120 Hz physics: the mean yaw rate stays within 6 % of 240 Hz at 2.7x less cost
        "physics": PhysicsSpec(physics_hz=120.0, substeps=6, solver_iterations=10),
    }
    return FlatNavEnv(**{**parts, **overrides})
