"""roughnav: a reproducible workbook of deep-RL mobile-robot navigation papers in PyBullet."""

__version__ = "0.1.0"
