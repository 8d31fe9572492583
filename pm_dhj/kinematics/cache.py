"""Kinematics stage, derived values of a mechanism computed once, kept beside it.

A :class:`~pm_dhj.mechanism.Mechanism` is frozen: nothing is written onto it. What an
algorithm derives from it once (the screw reference, the compiled tree, the home's working
mode) is kept here, in a weak dictionary keyed by the record: it lives as long as the record.
"""

from __future__ import annotations

import weakref
from typing import Callable, TypeVar

from pm_dhj.mechanism.record import Mechanism

T = TypeVar("T")

_DERIVED: weakref.WeakKeyDictionary[Mechanism, dict[str, object]] = weakref.WeakKeyDictionary()


def record_of(mech: Mechanism) -> Mechanism:
    """The record itself; for an engine that wraps one, its ``mechanism`` (so that the record
    and its engine share one cache)."""
    inner = getattr(mech, "mechanism", None)
    return inner if isinstance(inner, Mechanism) else mech


def once_per_model(mech: Mechanism, name: str, build: Callable[[Mechanism], T]) -> T:
    """``build(mech)``, computed once per mechanism and kept beside it (never on it: the
    record is frozen) under ``name``.

    Parameters
    ----------
    mech : Mechanism
        The record (an engine wrapping one is taken for its record).
    name : str
        What is derived (one entry per name and record).
    build : callable
        ``build(mech) -> value``, called once.

    Returns
    -------
    object
        The value ``build`` returned the first time.
    """
    record = record_of(mech)
    entries = _DERIVED.setdefault(record, {})
    if name not in entries:
        entries[name] = build(record)
    return entries[name]  # type: ignore[return-value]


__all__ = ["once_per_model", "record_of"]
