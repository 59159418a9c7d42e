"""The A3C network of Zhang et al. (Figs. 2-3): depth, elevation-map and orientation branches
merged into an LSTM with actor and critic heads.

- Depth branch: 4 conv layers (32, 32, 64, 64 filters), kernels 5, 4, 3, 3 ("decrease
  gradually from 5x5 to 3x3", Sec. III-B).
- Elevation branch: 4 conv layers (32, 32, 64, 64), kernels 7, 6, 5, 4 ("from 7x7 to 4x4").
- Orientation (alpha, beta, gamma) through a fully connected layer reshaped to the elevation
  branch's output volume (9 x 9 x 64 at 84 x 84 in the paper) and added element-wise, then one
  shared conv layer.
- The flattened depth features and merged features, concatenated, feed an LSTM; an actor
  layer gives the logits of the 4 actions (softmax), a critic layer the state value.

ReLU after every conv layer. The strides and paddings are in Fig. 3 only; ours (strides 2, 2,
1, 1 in both branches, no padding) give an elevation volume of 10 x 10 x 64 at 84 x 84 instead
of 9 x 9, and the orientation layer is sized to whatever volume the elevation branch gives,
so smaller images (a stated deviation of the quick profile) work unchanged.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from torch import nn

from roughnav.papers.a3c_rough_terrain.config import BEARING_ENCODINGS

N_ACTIONS = 4
"""Forward, backward, turn left, turn right (Sec. III-B)."""


def encode_orientation(orientation: torch.Tensor, encoding: str) -> torch.Tensor:
    """The orientation layer's input for ``orientation`` (B, 3): roll / pi, pitch / pi and
    the goal bearing / pi, as they are (``angle``) or with the bearing as its sine and cosine
    (``sincos``, (B, 4))."""
    if encoding == "angle":
        return orientation
    bearing = orientation[:, 2:3] * np.pi
    return torch.cat([orientation[:, :2], torch.sin(bearing), torch.cos(bearing)], dim=1)


def conv_stack(
    in_channels: int, filters: tuple[int, ...], kernels: tuple[int, ...], strides: tuple[int, ...]
) -> nn.Sequential:
    """Conv layers with ReLU after each, no padding."""
    layers: list[nn.Module] = []
    for out, k, s in zip(filters, kernels, strides, strict=True):
        layers += [nn.Conv2d(in_channels, out, k, stride=s), nn.ReLU()]
        in_channels = out
    return nn.Sequential(*layers)


def _probe(stack: nn.Sequential, size: int, name: str) -> torch.Tensor:
    """The output of ``stack`` for a ``size`` x ``size`` input; a ValueError if too small."""
    try:
        return stack(torch.zeros(1, 1, size, size))
    except RuntimeError:
        raise ValueError(f"{name}: {size} is too small for the conv layers of Fig. 3") from None


class TerrainA3CNet(nn.Module):
    """The recurrent actor-critic; satisfies :class:`roughnav.agents.a3c.RecurrentActorCritic`.

    Args:
        depth_size: side of the square depth image (84 in the paper).
        elevation_size: side of the square elevation map (84).
        lstm_size: the LSTM's hidden size (unstated; ours).
        filters: the conv filters of both branches (32, 32, 64, 64).
        train_conv: whether the learner trains the depth and elevation branches; ``False``
            keeps them at their (seeded) random initialisation, fixed random features: the
            gradient then reaches only the orientation layer, the merge layer, the LSTM and
            the heads (the paper trains them all).
        bearing_encoding: :data:`BEARING_ENCODINGS` (the paper's: ``angle``).
        orientation_skip: whether the encoded orientation also goes straight into the LSTM
            beside the conv features (Fig. 2 has it only through the orientation layer added
            to the elevation features).
    """

    def __init__(
        self,
        depth_size: int = 84,
        elevation_size: int = 84,
        lstm_size: int = 256,
        filters: tuple[int, ...] = (32, 32, 64, 64),
        train_conv: bool = True,
        bearing_encoding: str = "angle",
        orientation_skip: bool = False,
    ) -> None:
        super().__init__()
        if bearing_encoding not in BEARING_ENCODINGS:
            raise ValueError(
                f"bearing_encoding: unknown {bearing_encoding!r}; allowed: "
                + ", ".join(BEARING_ENCODINGS)
            )
        self.bearing_encoding, self.orientation_skip = bearing_encoding, orientation_skip
        self.depth_size, self.elevation_size, self.lstm_size = depth_size, elevation_size, lstm_size
        self.depth = conv_stack(1, filters, (5, 4, 3, 3), (2, 2, 1, 1))
        self.elevation = conv_stack(1, filters, (7, 6, 5, 4), (2, 2, 1, 1))
        self.train_conv = train_conv
        for p in (*self.depth.parameters(), *self.elevation.parameters()):
            p.requires_grad_(train_conv)
        with torch.no_grad():
            d = _probe(self.depth, depth_size, "depth_size")
            e = _probe(self.elevation, elevation_size, "elevation_size")
        self.volume = tuple(e.shape[1:])
        """The elevation branch's output (channels, height, width): the orientation's shape."""
        n_orientation = 3 if bearing_encoding == "angle" else 4
        self.orientation = nn.Linear(n_orientation, int(np.prod(self.volume)))
        channels = self.volume[0]
        self.merge = nn.Sequential(nn.Conv2d(channels, channels, 3, padding=1), nn.ReLU())
        features = d[0].numel() + int(np.prod(self.volume))
        features += n_orientation if orientation_skip else 0
        self.lstm = nn.LSTMCell(features, lstm_size)
        self.actor = nn.Linear(lstm_size, N_ACTIONS)
        self.critic = nn.Linear(lstm_size, 1)

    def initial_state(self) -> tuple[torch.Tensor, torch.Tensor]:
        return torch.zeros(1, self.lstm_size), torch.zeros(1, self.lstm_size)

    def features(
        self, depth: torch.Tensor, elevation: torch.Tensor, orientation: torch.Tensor
    ) -> torch.Tensor:
        """The LSTM's input for a batch: ``depth`` (B, 1, H, W), ``elevation`` (B, 1, c, c),
        ``orientation`` (B, 3)."""
        o = encode_orientation(orientation, self.bearing_encoding)
        e = self.elevation(elevation) + self.orientation(o).view(-1, *self.volume)
        merged = self.merge(e)
        parts = [self.depth(depth).flatten(1), merged.flatten(1)]
        return torch.cat([*parts, o] if self.orientation_skip else parts, dim=1)

    def step(
        self, obs: dict[str, Any], state: tuple[torch.Tensor, torch.Tensor]
    ) -> tuple[torch.Tensor, torch.Tensor, tuple[torch.Tensor, torch.Tensor]]:
        """One step on an env observation (a dict with ``depth``, ``elevation``,
        ``orientation``): logits [4], value [], the next LSTM state."""

        def batch(key: str) -> torch.Tensor:
            return torch.as_tensor(np.asarray(obs[key]), dtype=torch.float32).unsqueeze(0)

        x = self.features(batch("depth"), batch("elevation"), batch("orientation"))
        h, c = self.lstm(x, state)
        return self.actor(h)[0], self.critic(h)[0, 0], (h, c)

    def unroll(
        self, observations: list[dict[str, Any]], state: tuple[torch.Tensor, torch.Tensor]
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``(logits [T, 4], values [T])`` over a segment's observations from ``state``: the
        conv layers once over the whole segment, then the LSTM step by step; the same numbers
        as :meth:`step` after step."""

        def stack(key: str) -> torch.Tensor:
            return torch.as_tensor(np.stack([np.asarray(o[key]) for o in observations]),
                                   dtype=torch.float32)  # fmt: skip

        x = self.features(stack("depth"), stack("elevation"), stack("orientation"))
        h, c = state
        hidden = []
        for t in range(len(observations)):
            h, c = self.lstm(x[t : t + 1], (h, c))
            hidden.append(h)
        out = torch.cat(hidden)
        return self.actor(out), self.critic(out)[:, 0]
