"""roughnav.replay: the terrain mesh by hand, and a static page that replays what was drawn."""

import base64
import re

import numpy as np
import pytest
import umsgpack

from roughnav.replay import Replay, height_colours, terrain_mesh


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
