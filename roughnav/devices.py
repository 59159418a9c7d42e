"""Which torch device a run trains on: ``auto``, ``cpu`` or ``cuda``, resolved here and now."""

from __future__ import annotations

from roughnav.config import DEVICES, ParameterError

__all__ = ["DEVICES", "resolve_device"]


def resolve_device(name: str) -> str:
    """The device a run named ``name`` gets on this machine: ``"cpu"`` or ``"cuda"``.

    ``auto`` is ``cuda`` where ``torch.cuda.is_available()``, else ``cpu``; ``cuda`` where none
    is available is a :class:`ParameterError` naming ``device``, before any work starts.
    """
    if name not in DEVICES:
        raise ParameterError("device", f"unknown device {name!r}; allowed: {', '.join(DEVICES)}")
    if name == "cpu":
        return "cpu"
    import torch  # heavy: a device is checked before any work, torch loads only for auto/cuda

    if torch.cuda.is_available():
        return "cuda"
    if name == "cuda":
        raise ParameterError("device", "cuda is not available on this machine; allowed: auto, cpu")
    return "cpu"
