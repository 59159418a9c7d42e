"""The action-conditioned terrain model of Manderson et al. (Sec. III-A, E; Fig. 2), after Kahn
et al.'s generalized computation graphs (GCG, ICRA 2018).

:class:`TerrainModel` reads the state -- the last frames of the camera, stacked -- through a
convolutional encoder whose features set the initial state of an LSTM; the LSTM reads a
sequence of ``horizon`` steering actions and, after each, a head predicts the probabilities
of the terrain classes the vehicle will measure (the joint over the horizon is the product of
the per-step terms, Sec. III-A). The goal-conditioned form (Sec. III-E) passes the relative
waypoint through a fully connected layer and multiplies it into the convolutional features;
its second head predicts, from the state and goal, the H actions the vehicle recorded on its
way to that goal (hindsight relabelling, Sec. III-D), and a candidate sequence's distance to
the recorded one is its per-step absolute difference from that prediction. (The paper's
model predicts the distance itself; regressing the recorded actions and measuring the distance
from them gives the same ranking of candidates with a direct target -- ours.)

The loss (Sec. III-A) is the cross-entropy of the measured classes with an L2 penalty on the
weights (:func:`class_loss`); the goal head is fitted by squared error to the recorded
actions (:func:`action_loss`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Self

import torch
from torch import nn
from torch.nn import functional as F

N_CLASSES = 4
"""Smooth, medium, rough, obstacle (:class:`~roughnav.sim.terrain.TerrainClass`)."""


@dataclass(frozen=True)
class ModelShape:
    """What a :class:`TerrainModel` is made of (saved with its weights).

    Attributes:
        frames: stacked camera frames (the state; Sec. III-A: four).
        height, width: image size in pixels.
        horizon: H, the steps predicted (Kahn et al.: 16).
        conv: filters of the convolution layers (Kahn et al.: 32, 64, 64).
        kernels, strides: their kernel sizes and strides (Kahn et al.: 8, 4, 3 and 4, 2, 1).
        lstm: hidden size of the LSTM (Kahn et al.: 128).
        goal: whether the model is goal-conditioned (Sec. III-E).
    """

    frames: int = 4
    height: int = 36
    width: int = 64
    horizon: int = 16
    conv: tuple[int, ...] = (32, 64, 64)
    kernels: tuple[int, ...] = (8, 4, 3)
    strides: tuple[int, ...] = (4, 2, 1)
    lstm: int = 128
    goal: bool = False


class TerrainModel(nn.Module):
    """p(y_{t+i} | a_t .. a_{t+i-1}, s_t) for i = 1 .. H, and for a goal-conditioned model
    the predicted per-step distance to the recorded actions.

    ``forward(images, actions, goal=None)``: ``images`` ``(B, frames, height, width)`` in
    [0, 1], ``actions`` ``(B, H)`` steering in [-1, 1], ``goal`` ``(B, 2)`` -> class logits
    ``(B, H, 4)`` and per-step distances ``(B, H)`` of the actions from the recorded ones the
    goal head predicts (None without a goal head). For planning,
    :meth:`encode` one state and :meth:`predict` many sequences from it.
    """

    def __init__(self, shape: ModelShape) -> None:
        super().__init__()
        if not len(shape.conv) == len(shape.kernels) == len(shape.strides):
            raise ValueError("conv, kernels and strides: need one value per layer each")
        self.shape = shape
        layers: list[nn.Module] = []
        channels = shape.frames
        for filters, kernel, stride in zip(shape.conv, shape.kernels, shape.strides, strict=True):
            layers += [nn.Conv2d(channels, filters, kernel, stride), nn.ReLU()]
            channels = filters
        self.conv = nn.Sequential(*layers, nn.Flatten())
        try:
            with torch.no_grad():
                flat = self.conv(torch.zeros(1, shape.frames, shape.height, shape.width)).shape[1]
        except RuntimeError as err:
            raise ValueError(
                f"images of {shape.height} x {shape.width} are too small for the conv layers"
            ) from err
        self.goal_fc = nn.Linear(2, flat) if shape.goal else None
        if self.goal_fc is not None:
            # the product starts about the identity (bias 1), so a model initialised from a
            # terrain model keeps its features on average, and with weights of std 1 the goal
            # modulates them from the start (with std 0.1 a fit at quick left the goal unused:
            # the recorded sequence ranked first as often with the goal mirrored)
            nn.init.normal_(self.goal_fc.weight, std=1.0)
            nn.init.ones_(self.goal_fc.bias)
        self.init = nn.Linear(flat, 2 * shape.lstm)
        self.action_fc = nn.Linear(1, 16)
        self.lstm = nn.LSTM(16, shape.lstm, batch_first=True)
        self.class_head = nn.Sequential(
            nn.Linear(shape.lstm, 32), nn.ReLU(), nn.Linear(32, N_CLASSES)
        )
        self.action_head = (
            nn.Sequential(nn.Linear(shape.lstm, 64), nn.ReLU(), nn.Linear(64, shape.horizon))
            if shape.goal
            else None
        )

    def encode(
        self, images: torch.Tensor, goal: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The LSTM's initial (h, c), each ``(1, B, lstm)``, from the state (and goal)."""
        features = self.conv(images)
        if self.goal_fc is not None:
            if goal is None:
                raise ValueError("a goal-conditioned model needs a goal")
            features = features * self.goal_fc(goal)
        h, c = torch.tanh(self.init(features)).chunk(2, dim=1)
        return h.unsqueeze(0).contiguous(), c.unsqueeze(0).contiguous()

    def recorded_actions(self, state: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
        """The goal head: the H actions ``(B, H)`` in [-1, 1] that reached the goal, predicted
        from the encoded state (and goal) alone."""
        if self.action_head is None:
            raise ValueError("only a goal-conditioned model predicts recorded actions")
        return torch.tanh(self.action_head(state[0][0]))

    def predict(
        self, state: tuple[torch.Tensor, torch.Tensor], actions: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Class logits ``(K, H, 4)`` and distances ``(K, H)`` of ``K`` action sequences
        ``(K, H)`` from an encoded state (batch 1, broadcast to ``K``, or batch ``K``)."""
        h, c = state
        k = actions.shape[0]
        distance = None
        if self.action_head is not None:
            distance = (actions - self.recorded_actions(state)).abs()
        if h.shape[1] == 1 and k > 1:
            h, c = h.expand(-1, k, -1).contiguous(), c.expand(-1, k, -1).contiguous()
        x = F.relu(self.action_fc(actions.unsqueeze(-1)))
        out, _ = self.lstm(x, (h, c))
        return self.class_head(out), distance

    def forward(
        self, images: torch.Tensor, actions: torch.Tensor, goal: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        return self.predict(self.encode(images, goal), actions)

    def save(self, path: Path) -> None:
        """Weights and shape to ``path`` (a torch file)."""
        torch.save({"shape": asdict(self.shape), "state": self.state_dict()}, path)

    @classmethod
    def load(cls, path: Path) -> Self:
        data = torch.load(path, map_location="cpu", weights_only=True)
        raw = data["shape"]
        shape = ModelShape(**{k: tuple(v) if isinstance(v, list) else v for k, v in raw.items()})
        model = cls(shape)
        model.load_state_dict(data["state"])
        model.eval()
        return model


def class_loss(
    logits: torch.Tensor, labels: torch.Tensor, model: nn.Module, l2: float
) -> torch.Tensor:
    """Sec. III-A: cross-entropy of the measured classes ``(B, H)`` summed over the horizon,
    averaged over the batch, plus ``l2`` times the squared norm of the weights."""
    ce = F.cross_entropy(logits.reshape(-1, N_CLASSES), labels.reshape(-1), reduction="sum")
    penalty = sum(p.pow(2).sum() for name, p in model.named_parameters() if "weight" in name)
    return ce / labels.shape[0] + l2 * penalty


def action_loss(predicted: torch.Tensor, recorded: torch.Tensor) -> torch.Tensor:
    """Squared error of the goal head's predicted actions against the recorded ones."""
    return F.mse_loss(predicted, recorded)


def expected_class(logits: torch.Tensor) -> torch.Tensor:
    """Sum over classes of c p(c), per step: the quantity the planner minimises (Sec. III-B)."""
    classes = torch.arange(N_CLASSES, dtype=logits.dtype, device=logits.device)
    return (logits.softmax(-1) * classes).sum(-1)


def horizon_accuracy(logits: torch.Tensor, labels: torch.Tensor) -> list[float]:
    """Share of correct most-likely classes at each horizon step 1 .. H."""
    hit = (logits.argmax(-1) == labels).float()
    return [float(v) for v in hit.mean(0)]
