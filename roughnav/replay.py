"""3-D replays of episodes in meshcat, exported as one static HTML file that opens in any
browser without a server (three.js inlined; the scene and its animation embedded).

A replay is a scene (a terrain mesh or a flat arena with its walls, boxes, cylinders and
spheres, the goals) plus bodies that move (a vehicle box along recorded poses, moving obstacles
along their paths), with the path drawn as a line. Every moving body is a track of one
animation, so they play in step. Nothing here knows a paper: any notebook passes its poses and
its world, e.g.::

    replay = Replay()
    replay.terrain(heights, extent)              # or replay.arena(layout, duration)
    replay.goal(goal_xy, z)                      # or replay.goals([(x, y), ...])
    replay.vehicle(poses, dt, size=(0.6, 0.5, 0.3))
    replay.save(out, "replay")

The meshcat :class:`~meshcat.Visualizer` is driven through a window that records its commands
instead of sending them to a server, so no process or port is opened.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import meshcat
import meshcat.animation
import meshcat.geometry as g
import meshcat.transformations as tf
import numpy as np
import umsgpack

from roughnav.results import out_path
from roughnav.sim.arenas import Layout, MovingObstacle, Obstacle

_VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{margin: 0;}} #meshcat-pane {{width: 100vw; height: 100vh; overflow: hidden;}}
#caption {{position: absolute; left: 1em; top: 1em; font: 14px sans-serif; color: #222;
background: rgba(255, 255, 255, 0.8); padding: 0.4em 0.6em; max-width: 40em;}}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="caption">{caption}</div>
<script>{viewer}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = [{commands}];
commands.forEach(function (c) {{
  var raw = atob(c), bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}});
</script>
</body>
</html>
"""


class _RecordingWindow:
    """A meshcat window that keeps every command, packed as the server would forward it."""

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command: Any) -> None:
        self.commands.append(umsgpack.packb(command.lower()))


def terrain_mesh(
    heights: np.ndarray, extent: Sequence[float], stride: int = 1
) -> g.TriangularMeshGeometry:
    """A heightfield as a triangle mesh: ``heights[j, i]`` at x = ``xs[i]``, y = ``ys[j]`` over
    ``extent`` (x_min, x_max, y_min, y_max), every ``stride``-th sample."""
    h = np.asarray(heights, dtype=np.float64)[::stride, ::stride]
    ny, nx = h.shape
    x_min, x_max, y_min, y_max = extent
    xs, ys = np.linspace(x_min, x_max, nx), np.linspace(y_min, y_max, ny)
    xx, yy = np.meshgrid(xs, ys)
    vertices = np.column_stack([xx.ravel(), yy.ravel(), h.ravel()])
    idx = np.arange(nx * ny).reshape(ny, nx)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    faces = np.concatenate([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    return g.TriangularMeshGeometry(vertices, faces)


def height_colours(z: np.ndarray) -> np.ndarray:
    """Vertex colours from low (blue-grey) to high (sand), for a mesh's heights ``z``."""
    t = (z - z.min()) / max(float(np.ptp(z)), 1e-9)
    low, high = np.array([0.35, 0.42, 0.55]), np.array([0.85, 0.75, 0.55])
    return (low + t[:, None] * (high - low)).astype(np.float32)


class Replay:
    """One episode's scene and animation; :meth:`save` writes the static HTML page."""

    def __init__(self) -> None:
        self.window = _RecordingWindow()
        self.vis = meshcat.Visualizer(window=self.window)
        self.vis["/Background"].set_property("top_color", [0.9, 0.93, 1.0])
        self.vis["/Background"].set_property("bottom_color", [1.0, 1.0, 1.0])
        self.frames = 0
        self.rate = 30
        """Animation frames per second."""
        self._animation = meshcat.animation.Animation(default_framerate=self.rate)
        self._animated = False
        self._sent = False

    @property
    def commands(self) -> int:
        """How many meshcat commands the page replays."""
        return len(self.window.commands)

    def view(self, centre: Sequence[float], size: float) -> None:
        """Aim the camera at ``centre`` (x, y, z) from far enough to see ``size`` m around it,
        from the south-east and above (the viewer's default camera sits 3 m from the origin)."""
        self.vis["/Cameras/default"].set_transform(tf.translation_matrix(list(centre)))
        # the camera's own frame has y up: back along +x and -y (world), and up
        d = 0.75 * size
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [d, 0.9 * d, d])

    def terrain(self, heights: np.ndarray, extent: Sequence[float], stride: int = 1) -> None:
        """The ground as a heightfield mesh, coloured by height; the camera sees all of it."""
        x0, x1, y0, y1 = extent
        self.view((0.5 * (x0 + x1), 0.5 * (y0 + y1), float(np.mean(heights))),
                  max(x1 - x0, y1 - y0))  # fmt: skip
        mesh = terrain_mesh(heights, extent, stride)
        colours = height_colours(mesh.vertices[:, 2])
        mesh = g.TriangularMeshGeometry(mesh.vertices, mesh.faces, color=colours)
        material = g.MeshLambertMaterial(vertexColors=True)
        self.vis["world/terrain"].set_object(mesh, material)

    def ground(self, size: Sequence[float], centre: Sequence[float] = (0.0, 0.0)) -> None:
        """A flat floor of ``size`` (x, y) m around ``centre``."""
        self.vis["world/ground"].set_object(
            g.Box([size[0], size[1], 0.01]), g.MeshLambertMaterial(color=0xB0B0A8)
        )
        self.vis["world/ground"].set_transform(tf.translation_matrix([*centre, -0.005]))

    def box(
        self,
        name: str,
        centre: Sequence[float],
        size: Sequence[float],
        yaw: float = 0.0,
        colour: int = 0x7A6A5A,
    ) -> None:
        """A static box obstacle."""
        node = self.vis[f"world/obstacles/{name}"]
        node.set_object(g.Box(list(size)), g.MeshLambertMaterial(color=colour))
        node.set_transform(tf.translation_matrix(list(centre)) @ tf.rotation_matrix(yaw, [0, 0, 1]))

    def obstacle(self, name: str, obstacle: Obstacle, colour: int = 0x7A6A5A) -> None:
        """A static obstacle standing on the ground: a box, an upright cylinder or a sphere."""
        node = self.vis[f"world/obstacles/{name}"]
        node.set_object(_geometry(obstacle), g.MeshLambertMaterial(color=colour))
        node.set_transform(_placement(obstacle, obstacle.x, obstacle.y))

    def arena(self, layout: Layout, duration: float = 0.0, dt: float = 0.1) -> None:
        """A flat arena (centred on the origin, as :class:`~roughnav.sim.arenas.Arena` builds
        it): its floor, boundary walls, static obstacles, and its moving obstacles animated
        along their paths for ``duration`` s (a key frame every ``dt`` s); the camera sees
        all of it."""
        sx, sy, t = layout.size_x, layout.size_y, layout.wall_thickness
        self.view((0.0, 0.0, 0.0), max(sx, sy))
        self.ground((sx + 2 * t, sy + 2 * t))
        if layout.walls:
            h = layout.wall_height
            sides = {
                "north": (0.0, 0.5 * (sy + t), sx + 2 * t, t),
                "south": (0.0, -0.5 * (sy + t), sx + 2 * t, t),
                "east": (0.5 * (sx + t), 0.0, t, sy),
                "west": (-0.5 * (sx + t), 0.0, t, sy),
            }
            for name, (x, y, lx, ly) in sides.items():  # fmt: skip
                self.box(f"wall_{name}", (x, y, 0.5 * h), (lx, ly, h), colour=0x9A9A94)
        for k, obstacle in enumerate(layout.obstacles):
            self.obstacle(f"static{k}", obstacle)
        times = np.arange(0.0, duration + 1e-9, dt) if duration > 0 else np.zeros(1)
        for k, mover in enumerate(layout.moving):
            self.mover(f"moving{k}", mover, times)

    def mover(self, name: str, mover: MovingObstacle, times: np.ndarray) -> None:
        """A moving obstacle (orange), at its path position at each of ``times`` (s)."""
        path = f"world/moving/{name}"
        self.vis[path].set_object(_geometry(mover.obstacle),
                                  g.MeshLambertMaterial(color=0xFF7F0E))  # fmt: skip
        for t in np.atleast_1d(times):
            x, y = mover.position(float(t))
            self._key(path, float(t), _placement(mover.obstacle, x, y))

    def goals(self, points: Sequence[Sequence[float]], z: float = 0.0, radius: float = 0.2) -> None:
        """Several goals in the order they are driven to, each a translucent disc (the first
        darkest) with a post."""
        for k, xy in enumerate(points):
            opacity = 0.8 - 0.45 * k / max(1, len(points) - 1)
            self.goal(xy, z, radius, name=f"goal{k}", opacity=opacity)

    def goal(
        self,
        xy: Sequence[float],
        z: float,
        radius: float = 0.5,
        name: str = "goal",
        opacity: float = 0.5,
    ) -> None:
        """The goal: a translucent green disc of ``radius`` m and a marker post."""
        node = self.vis[f"world/{name}"]
        node.set_object(
            g.Cylinder(0.05, radius),
            g.MeshLambertMaterial(color=0x2CA02C, opacity=opacity, transparent=True),
        )
        # meshcat's cylinder stands along y: turn it upright
        node.set_transform(
            tf.translation_matrix([xy[0], xy[1], z + 0.03])
            @ tf.rotation_matrix(math.pi / 2, [1, 0, 0])
        )

    def path(self, points: np.ndarray, colour: int = 0xD62728, lift: float = 0.05) -> None:
        """The driven path as a line through ``points`` (N, 3), ``lift`` m above them."""
        pts = np.asarray(points, dtype=np.float32).copy()
        pts[:, 2] += lift
        self.vis["world/path"].set_object(
            g.Line(g.PointsGeometry(pts.T), g.LineBasicMaterial(color=colour, linewidth=3))
        )

    def vehicle(
        self,
        poses: np.ndarray,
        dt: float,
        size: Sequence[float] = (0.6, 0.5, 0.3),
        colour: int = 0x1F77B4,
        rate: int = 30,
        centre_above_base: float = 0.0,
    ) -> None:
        """A box of ``size`` (m) driven along ``poses`` (N, 4: x, y, z of the robot's base
        frame, yaw), one pose every ``dt`` s, as a meshcat animation played at ``rate`` frames
        per second; the box's centre sits ``centre_above_base`` m above the base frame (0 for
        a robot whose base frame is its chassis centre)."""
        poses = np.asarray(poses, dtype=float)
        if poses.ndim != 2 or poses.shape[1] != 4:
            raise ValueError(f"poses: expected (N, 4) x, y, z, yaw, got {poses.shape}")
        if rate != self.rate:
            raise ValueError(f"rate: this replay animates at {self.rate} frames per second")
        node = self.vis["world/vehicle"]
        node.set_object(g.Box(list(size)), g.MeshLambertMaterial(color=colour))
        for k, (x, y, z, yaw) in enumerate(poses):
            self._key(
                "world/vehicle",
                k * dt,
                tf.translation_matrix([x, y, z + centre_above_base])
                @ tf.rotation_matrix(yaw, [0, 0, 1]),
            )

    def _key(self, path: str, t: float, transform: np.ndarray) -> None:
        """A key frame of ``path`` at ``t`` s in the one animation every moving body shares."""
        frame = round(t * self.rate)
        with self._animation.at_frame(self.vis, frame) as f:
            f[path].set_transform(transform)
        self.frames = max(self.frames, frame + 1)
        self._animated = True

    def _send_animation(self) -> None:
        if self._animated and not self._sent:
            self.vis.set_animation(self._animation, play=True, repetitions=1000)
            self._sent = True

    def html(self, title: str = "roughnav replay", caption: str = "") -> str:
        """The page: the viewer's script, then every recorded command (the animation, sent
        once, last)."""
        self._send_animation()
        commands = ",".join(f'"{base64.b64encode(c).decode()}"' for c in self.window.commands)
        return _PAGE.format(
            title=title, caption=caption, viewer=_VIEWER_JS.read_text(), commands=commands
        )

    def save(
        self, out_dir: str | Path, name: str, title: str = "roughnav replay", caption: str = ""
    ) -> Path:
        """Write the static HTML page ``<out_dir>/<name>.html`` atomically; returns its path."""
        target = out_path(out_dir, f"{name}.html")
        tmp = target.with_name(f".{target.name}.tmp")
        tmp.write_text(self.html(title, caption), encoding="utf-8")
        tmp.replace(target)
        return target


def flat_episode(
    layout: Layout,
    poses: np.ndarray,
    dt: float,
    goals: Sequence[Sequence[float]],
    size: Sequence[float],
    goal_radius: float = 0.2,
    centre_above_base: float = 0.0,
) -> Replay:
    """One episode in a flat arena: the arena (its movers animated for the episode's length),
    the goals in order, the driven path and the vehicle, a box of ``size`` along ``poses``
    (N, 4: x, y, z of the base frame, yaw; one every ``dt`` s)."""
    poses = np.asarray(poses, dtype=float)
    replay = Replay()
    replay.arena(layout, duration=(len(poses) - 1) * dt, dt=max(dt, 0.1))
    replay.goals(goals, radius=goal_radius)
    replay.path(poses[:, :3], lift=0.02)
    replay.vehicle(poses, dt, size=size, centre_above_base=centre_above_base)
    return replay


def _geometry(obstacle: Obstacle) -> Any:
    if obstacle.shape == "box":
        return g.Box([2 * obstacle.half_x, 2 * obstacle.half_y, obstacle.height])
    if obstacle.shape == "cylinder":
        return g.Cylinder(obstacle.height, obstacle.half_x)
    return g.Sphere(obstacle.half_x)


def _placement(obstacle: Obstacle, x: float, y: float) -> np.ndarray:
    """Where an obstacle's shape goes for a footprint centred at ``(x, y)`` on the ground."""
    centre = tf.translation_matrix([x, y, 0.5 * obstacle.height])
    if obstacle.shape == "cylinder":  # meshcat's cylinder stands along y: turn it upright
        return centre @ tf.rotation_matrix(math.pi / 2, [1, 0, 0])
    return centre @ tf.rotation_matrix(obstacle.yaw, [0, 0, 1])
