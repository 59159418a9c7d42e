"""The A3C terrain network: the branches' shapes, the orientation volume added to the
elevation features, the recurrent state, and gradients reaching every branch."""

import numpy as np
import pytest
import torch

from roughnav.papers.a3c_rough_terrain.network import N_ACTIONS, TerrainA3CNet


def obs(size=84, cells=84, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "depth": rng.random((1, size, size), dtype=np.float32),
        "elevation": rng.uniform(-1, 1, (1, cells, cells)).astype(np.float32),
        "orientation": rng.uniform(-1, 1, 3).astype(np.float32),
    }


@pytest.mark.parametrize(("size", "volume"), [(84, (64, 10, 10)), (64, (64, 5, 5))])
def test_the_elevation_volume_sets_the_orientation_layer(size, volume):
    net = TerrainA3CNet(depth_size=size, elevation_size=size, lstm_size=32)
    assert net.volume == volume
    assert net.orientation.out_features == int(np.prod(volume))
    logits, value, (h, _) = net.step(obs(size, size), net.initial_state())
    assert logits.shape == (N_ACTIONS,) and value.shape == () and h.shape == (1, 32)


def test_the_lstm_carries_state_between_steps():
    net = TerrainA3CNet(depth_size=64, elevation_size=64, lstm_size=16)
    o = obs(64, 64)
    first, _, state = net.step(o, net.initial_state())
    second, _, _ = net.step(o, state)
    again, _, _ = net.step(o, net.initial_state())
    assert not torch.allclose(first, second)  # same input, other state
    assert torch.allclose(first, again)


def test_every_branch_gets_a_gradient():
    torch.manual_seed(0)
    net = TerrainA3CNet(depth_size=64, elevation_size=64, lstm_size=16)
    _, _, state = net.step(obs(64, 64), net.initial_state())
    logits, value, _ = net.step(obs(64, 64, seed=1), state)  # a second step: the LSTM's
    (logits.sum() + value).backward()  # recurrent weights act on a nonzero state
    for name in ("depth", "elevation", "orientation", "merge", "lstm", "actor", "critic"):
        grads = [p.grad for p in getattr(net, name).parameters()]
        assert all(g is not None and g.abs().sum() > 0 for g in grads), name


def test_orientation_changes_the_output():
    net = TerrainA3CNet(depth_size=64, elevation_size=64, lstm_size=16)
    a, b = obs(64, 64), obs(64, 64)
    b["orientation"] = -a["orientation"]
    la, _, _ = net.step(a, net.initial_state())
    lb, _, _ = net.step(b, net.initial_state())
    assert not torch.allclose(la, lb)


def test_an_image_too_small_for_the_branches_is_a_clear_error():
    with pytest.raises(ValueError, match="depth_size: 24 is too small"):
        TerrainA3CNet(depth_size=24, elevation_size=64)


def test_the_batched_unroll_gives_the_numbers_of_step_after_step():
    torch.manual_seed(0)
    net = TerrainA3CNet(32, 48, 16, (8, 8, 16, 16))
    rng = np.random.default_rng(1)
    observations = [
        {
            "depth": rng.random((1, 32, 32), dtype=np.float32),
            "elevation": rng.random((1, 48, 48), dtype=np.float32),
            "orientation": rng.uniform(-1, 1, 3).astype(np.float32),
        }
        for _ in range(5)
    ]
    state = (torch.randn(1, 16), torch.randn(1, 16))
    logits, values = net.unroll(observations, state)
    s = state
    for t, obs in enumerate(observations):
        step_logits, value, s = net.step(obs, s)
        torch.testing.assert_close(logits[t], step_logits)
        torch.testing.assert_close(values[t], value)
