"""Devices: ``auto`` resolves to what this machine has; an unavailable ``cuda`` fails fast."""

import dataclasses

import pytest

from roughnav import registry, runner
from roughnav.config import PaperConfig, ParameterError, param
from roughnav.devices import DEVICES, resolve_device


@dataclasses.dataclass(frozen=True)
class DeviceConfig(PaperConfig):
    device: str = param("auto", "torch device", "test fixture", choices=DEVICES)


def test_auto_is_cuda_where_torch_sees_a_gpu_else_cpu():
    torch = pytest.importorskip("torch")
    assert resolve_device("auto") == ("cuda" if torch.cuda.is_available() else "cpu")
    assert resolve_device("cpu") == "cpu"


def test_an_unknown_device_names_the_parameter_and_the_allowed_values():
    with pytest.raises(ParameterError, match="device: unknown device 'tpu'; allowed: auto, cpu"):
        resolve_device("tpu")


def test_cuda_without_a_gpu_fails_when_the_job_is_planned(monkeypatch, tmp_path):
    torch = pytest.importorskip("torch")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert resolve_device("auto") == "cpu"
    paper = registry.Paper("device_toy", "toy", DeviceConfig)
    with pytest.raises(ParameterError, match="device: cuda is not available"):
        runner.make_job(paper, "smoke", None, {"device": "cuda"}, tmp_path)
    job = runner.make_job(paper, "smoke", None, {"device": "cpu"}, tmp_path)
    assert job.device == "cpu"
    assert not any(tmp_path.iterdir())
