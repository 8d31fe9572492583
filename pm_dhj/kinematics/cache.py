"""Kinematics stage, derived values of a model computed once."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

if TYPE_CHECKING:  # annotations only
    from pm_dhj.build.closed_loop import ClosedLoopModel


def once_per_model(clm: ClosedLoopModel, name: str, build: Callable) -> Any:
    """``build(clm)``, computed once per loaded model and kept on it as ``_<name>`` (a model is
    a constant description: what is derived from it never changes)."""
    key = f"_{name}"
    cached = getattr(clm, key, None)
    if cached is None:
        cached = build(clm)
        object.__setattr__(clm, key, cached)
    return cached
