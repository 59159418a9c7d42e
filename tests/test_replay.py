"""roughnav.replay: the terrain mesh by hand, and a static page that replays what was drawn."""

import base64
import re

import numpy as np
import pytest
import umsgpack

from roughnav.replay import Replay, height_colours, terrain_mesh
from roughnav.sim.arenas import Layout, MovingObstacle, Obstacle


def test_the_terrain_mesh_puts_each_height_at_its_cell_and_two_triangles_per_cell():
    heights = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])  # 2 rows (y) x 3 columns (x)
    mesh = terrain_mesh(heights, (0.0, 2.0, 10.0, 11.0))
    assert mesh.vertices.shape == (6, 3)
    np.testing.assert_allclose(mesh.vertices[0], [0.0, 10.0, 0.0])
    np.testing.assert_allclose(mesh.vertices[2], [2.0, 10.0, 2.0])
    np.testing.assert_allclose(mesh.vertices[4], [1.0, 11.0, 4.0])
    assert mesh.faces.shape == (2 * (3 - 1) * (2 - 1), 3)
    assert mesh.faces.max() == 5


def test_height_colours_run_from_the_lowest_to_the_highest_colour():
    c = height_colours(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(c[0], [0.35, 0.42, 0.55], atol=1e-6)
    np.testing.assert_allclose(c[2], [0.85, 0.75, 0.55], atol=1e-6)


def test_the_page_replays_every_command_drawn(tmp_path):
    replay = Replay()
    replay.terrain(np.zeros((4, 4)), (0.0, 3.0, 0.0, 3.0))
    replay.goal((2.0, 2.0), 0.0)
    poses = np.array([[0.5 + 0.1 * k, 0.5, 0.0, 0.0] for k in range(5)])
    replay.path(poses[:, :3])
    replay.vehicle(poses, dt=0.2)
    page = replay.save(tmp_path, "episode", caption="a <b>test</b>")
    assert page == tmp_path / "episode.html"
    assert not list(tmp_path.glob(".*.tmp"))
    html = page.read_text()
    assert "MeshCat.Viewer" in html and "a <b>test</b>" in html
    blobs = re.search(r"var commands = \[(.*)\];", html).group(1).split(",")
    assert len(blobs) == replay.commands
    decoded = [umsgpack.unpackb(base64.b64decode(b.strip('"'))) for b in blobs]
    kinds = {(d["type"], d["path"]) for d in decoded}
    assert ("set_object", "/meshcat/world/terrain") in kinds
    assert ("set_object", "/meshcat/world/vehicle") in kinds
    [anim] = [d for d in decoded if d["type"] == "set_animation"]
    # one key frame per pose: 0.2 s apart at 30 frames per second
    [track] = anim["animations"]
    position = next(t for t in track["clip"]["tracks"] if t["name"] == ".position")
    assert [k["time"] for k in position["keys"]] == [0, 6, 12, 18, 24]
    # the box's centre is the recorded base frame (the vehicle's chassis centre)
    assert position["keys"][1]["value"] == pytest.approx([0.6, 0.5, 0.0])


def _decoded(replay: Replay, tmp_path) -> list[dict]:
    html = replay.save(tmp_path, "page").read_text()
    blobs = re.search(r"var commands = \[(.*)\];", html).group(1).split(",")
    return [umsgpack.unpackb(base64.b64decode(b.strip('"'))) for b in blobs]


def test_an_arena_draws_its_walls_and_obstacles_and_moves_its_movers_with_the_vehicle(tmp_path):
    mover = MovingObstacle(Obstacle.box(0, 0, (0.2, 0.2, 0.4)), ((0.0, 1.0), (1.0, 1.0)), 0.5)
    statics = (Obstacle.cylinder(1.0, -1.0, 0.2, 0.6), Obstacle.sphere(-1.0, 0.5, 0.3))
    layout = Layout(4.0, 3.0, obstacles=statics, moving=(mover,))
    replay = Replay()
    replay.arena(layout, duration=3.0, dt=1.0)
    replay.goals([(1.0, 1.0), (-1.0, -1.0)])
    replay.vehicle(np.array([[0.0, 0.0, 0.1, 0.0], [0.1, 0.0, 0.1, 0.0]]), dt=0.5)
    decoded = _decoded(replay, tmp_path)
    objects = {d["path"]: d["object"] for d in decoded if d["type"] == "set_object"}
    walls = [p for p in objects if "/wall_" in p]
    assert len(walls) == 4
    geometry = {p.rsplit("/", 1)[1]: objects[p]["geometries"][0]["type"] for p in objects}
    assert geometry["static0"] == "CylinderGeometry" and geometry["static1"] == "SphereGeometry"
    assert geometry["moving0"] == "BoxGeometry"
    assert {"goal0", "goal1"} <= set(geometry)
    # the cylinder's centre is half its height up
    placed = {d["path"]: d["matrix"] for d in decoded if d["type"] == "set_transform"}
    centre = np.asarray(placed["/meshcat/world/obstacles/static0"]).reshape(4, 4).T[:3, 3]
    np.testing.assert_allclose(centre, [1.0, -1.0, 0.3])
    # one animation: the vehicle and the mover, each keyed at its own times
    [anim] = [d for d in decoded if d["type"] == "set_animation"]
    tracks = {t["path"]: t for t in anim["animations"]}
    assert set(tracks) == {"/meshcat/world/moving/moving0", "/meshcat/world/vehicle"}
    keys = next(k for k in tracks["/meshcat/world/moving/moving0"]["clip"]["tracks"]
                if k["name"] == ".position")["keys"]  # fmt: skip
    # 0.5 m/s along 1 m and back: x = 0, 0.5, 1, 0.5 at t = 0, 1, 2, 3 s (30 frames a second)
    assert [k["time"] for k in keys] == [0, 30, 60, 90]
    assert [k["value"] for k in keys] == [pytest.approx([x, 1.0, 0.2]) for x in (0, 0.5, 1, 0.5)]
    assert replay.frames == 91
    # the camera backs off to see the 4 m arena (the viewer's default sits 3 m away)
    [aim] = [d for d in decoded if d["type"] == "set_property" and d["property"] == "position"]
    assert aim["path"] == "/Cameras/default/rotated/<object>"
    assert aim["value"] == pytest.approx([3.0, 2.7, 3.0])
