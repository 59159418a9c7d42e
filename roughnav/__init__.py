"""roughnav: a reproducible workbook of deep-RL mobile-robot navigation papers in PyBullet.

Importing it registers the workbook's gymnasium environments (``roughnav/...-v0``), so
``gymnasium.make("roughnav/FlatLidarNav-v0")`` works after ``import roughnav``.
"""

from roughnav.envs import PRESETS, register_envs

__version__ = "0.1.0"
ENV_IDS: list[str] = register_envs()

__all__ = ["ENV_IDS", "PRESETS", "__version__", "register_envs"]
