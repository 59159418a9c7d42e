"""The terrain model: output shapes per horizon step, the goal head, the loss, save/load."""

from __future__ import annotations

import pytest
import torch

from roughnav.models.terrain import (
    N_CLASSES,
    ModelShape,
    TerrainModel,
    action_loss,
    class_loss,
    expected_class,
    horizon_accuracy,
)

SMALL = ModelShape(frames=4, height=36, width=64, horizon=5, lstm=16)


@pytest.mark.parametrize("goal", [False, True])
def test_one_prediction_per_horizon_step_and_class(goal):
    torch.manual_seed(0)
    model = TerrainModel(ModelShape(**{**SMALL.__dict__, "goal": goal}))
    images, actions = torch.rand(3, 4, 36, 64), torch.rand(3, 5) * 2 - 1
    logits, distance = model(images, actions, torch.rand(3, 2) if goal else None)
    assert logits.shape == (3, 5, N_CLASSES)
    assert (distance is None) == (not goal)
    if goal:
        assert distance.shape == (3, 5)
        with pytest.raises(ValueError, match="goal"):
            model(images, actions)


def test_many_sequences_from_one_encoded_state_equal_one_by_one():
    torch.manual_seed(1)
    model = TerrainModel(SMALL).eval()
    image, seqs = torch.rand(1, 4, 36, 64), torch.rand(7, 5) * 2 - 1
    together, _ = model.predict(model.encode(image), seqs)
    alone = torch.cat([model(image, seqs[i : i + 1])[0] for i in range(7)])
    assert torch.allclose(together, alone, atol=1e-5)


def test_a_prediction_depends_on_the_later_actions_only_from_then_on():
    torch.manual_seed(2)
    model = TerrainModel(SMALL).eval()
    image = torch.rand(1, 4, 36, 64)
    a = torch.zeros(1, 5)
    b = a.clone()
    b[0, 3] = 1.0
    la, lb = model(image, a)[0], model(image, b)[0]
    assert torch.allclose(la[:, :3], lb[:, :3])  # steps 1-3 follow actions 0-2 only
    assert not torch.allclose(la[:, 3:], lb[:, 3:])


def test_class_loss_is_the_summed_cross_entropy_plus_l2():
    model = TerrainModel(SMALL)
    logits = torch.zeros(2, 5, N_CLASSES)  # uniform: -log(1/4) per step
    labels = torch.zeros(2, 5, dtype=torch.long)
    plain = class_loss(logits, labels, model, 0.0)
    assert float(plain) == pytest.approx(5 * torch.log(torch.tensor(4.0)).item(), rel=1e-6)
    norm = sum(float(p.pow(2).sum()) for n, p in model.named_parameters() if "weight" in n)
    assert float(class_loss(logits, labels, model, 0.1)) == pytest.approx(
        float(plain) + 0.1 * norm, rel=1e-5
    )


def test_distances_from_the_predicted_recorded_actions_expected_class_and_accuracy():
    torch.manual_seed(4)
    model = TerrainModel(ModelShape(**{**SMALL.__dict__, "goal": True})).eval()
    state = model.encode(torch.rand(1, 4, 36, 64), torch.rand(1, 2))
    seqs = torch.rand(6, 5) * 2 - 1
    _, distance = model.predict(state, seqs)
    assert torch.allclose(distance, (seqs - model.recorded_actions(state)).abs())
    assert float(action_loss(torch.zeros(1, 3), torch.tensor([[1.0, 0.0, -1.0]]))) == pytest.approx(
        2 / 3
    )
    probs = torch.tensor([[[0.5, 0.5, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]])
    assert expected_class(probs.log())[0].tolist() == pytest.approx([0.5, 3.0])
    logits = torch.tensor([[[9.0, 0, 0, 0], [0, 9.0, 0, 0]], [[9.0, 0, 0, 0], [9.0, 0, 0, 0]]])
    assert horizon_accuracy(logits, torch.tensor([[0, 1], [2, 1]])) == [0.5, 0.5]
    with pytest.raises(ValueError, match="goal-conditioned"):
        TerrainModel(SMALL).recorded_actions(state)


def test_save_load_round_trip(tmp_path):
    torch.manual_seed(3)
    model = TerrainModel(ModelShape(**{**SMALL.__dict__, "goal": True})).eval()
    model.save(tmp_path / "m.pt")
    again = TerrainModel.load(tmp_path / "m.pt")
    assert again.shape == model.shape
    x, a, g = torch.rand(2, 4, 36, 64), torch.rand(2, 5), torch.rand(2, 2)
    for u, v in zip(model(x, a, g), again(x, a, g), strict=True):
        assert torch.equal(u, v)


def test_images_too_small_for_the_convolutions_are_refused():
    with pytest.raises(ValueError, match="too small"):
        TerrainModel(ModelShape(height=20, width=20))
