"""Model stage, the generator's numbers: floats, or another number type while recording.

While :func:`pm_dhj.model.placements.placements` records, the generator's placements are
computed in that number type (dual numbers) through the few functions here (Rodrigues,
roll-pitch-yaw)."""

from __future__ import annotations

import math
import threading

import numpy as np
import pinocchio as pin

_STATE = threading.local()
"""While :func:`pm_dhj.model.placements.placements` records: ``lift(field, value)`` (the
number type) and ``recorder()`` (a builder that records)."""


def _recording() -> bool:
    return getattr(_STATE, "lift", None) is not None


def _real(x):
    """A number as a float, or (placements recorded with dual numbers) as it is."""
    return x if _recording() else float(x)


def _exp3(v):
    """``pin.exp3`` (Rodrigues), also for a vector of dual numbers (:func:`placements`)."""
    if not _recording():
        return pin.exp3(np.asarray(v, float))
    v = np.asarray(v, dtype=object)
    angle = _sqrt(sum(v * v))
    if float(getattr(angle, "value", angle)) < 1e-300:
        return np.eye(3)
    k = v / angle
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]], dtype=object)
    return np.eye(3) + np.sin(angle) * cross + (1.0 - np.cos(angle)) * (cross @ cross)


def _matrix_to_rpy(rotation):
    """``pin.rpy.matrixToRpy``, also for a rotation of dual numbers (away from pitch +-90
    deg, where the generator's rotations are)."""
    if not _recording():
        return tuple(pin.rpy.matrixToRpy(np.asarray(rotation, float)))
    r = np.asarray(rotation, dtype=object)
    pitch = np.arctan2(-r[2, 0] + 0.0 * r[0, 0], _sqrt(r[0, 0] ** 2 + r[1, 0] ** 2))
    return (np.arctan2(r[2, 1] + 0.0 * r[2, 2], r[2, 2]), pitch,
            np.arctan2(r[1, 0] + 0.0 * r[0, 0], r[0, 0]))


def _sqrt(x):
    return x.sqrt() if hasattr(x, "sqrt") else math.sqrt(x)
