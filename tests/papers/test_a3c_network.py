"""The A3C terrain network: the branches' shapes, the orientation volume added to the
elevation features, the recurrent state, and gradients reaching every branch."""

import numpy as np
import pytest
import torch

from roughnav.papers.a3c_rough_terrain.network import N_ACTIONS, TerrainA3CNet, encode_orientation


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


def test_sincos_reads_a_goal_just_behind_the_same_on_both_sides_of_the_wrap():
    left, right = torch.tensor([[0.1, -0.2, 0.999]]), torch.tensor([[0.1, -0.2, -0.999]])
    ahead = encode_orientation(torch.tensor([[0.0, 0.0, 0.0]]), "sincos")
    torch.testing.assert_close(ahead, torch.tensor([[0.0, 0.0, 0.0, 1.0]]))
    a, b = encode_orientation(left, "sincos"), encode_orientation(right, "sincos")
    torch.testing.assert_close(a[:, :2], left[:, :2])
    assert abs(a[0, 3] + 1) < 1e-4 and abs(b[0, 3] + 1) < 1e-4  # cos(+-0.999 pi) ~ -1
    assert (a - b).abs().max() < 0.01  # 2 * sin(0.001 pi) apart, not 2 as the raw angles
    torch.testing.assert_close(encode_orientation(left, "angle"), left)


def test_the_orientation_skip_feeds_the_encoded_orientation_to_the_lstm():
    plain = TerrainA3CNet(32, 48, 16, (8, 8, 16, 16))
    skip = TerrainA3CNet(32, 48, 16, (8, 8, 16, 16), bearing_encoding="sincos",
                         orientation_skip=True)  # fmt: skip
    assert skip.orientation.in_features == 4
    assert skip.lstm.input_size == plain.lstm.input_size + 4
    o = {k: torch.as_tensor(v).unsqueeze(0) for k, v in obs(32, 48).items()}
    x = skip.features(o["depth"], o["elevation"], o["orientation"])
    torch.testing.assert_close(x[0, -4:], encode_orientation(o["orientation"], "sincos")[0])


def test_an_unknown_bearing_encoding_is_a_clear_error():
    with pytest.raises(ValueError, match="bearing_encoding: unknown 'degrees'"):
        TerrainA3CNet(32, 48, 16, bearing_encoding="degrees")
