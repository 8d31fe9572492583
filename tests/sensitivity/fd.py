"""Central finite differences of the engine's own outputs: the independent reference of the
sensitivity tests (never used by the library)."""

from __future__ import annotations

import functools
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import pm_dhj
from pm_dhj.dhj.evaluate import evaluate

SCALARS = ("cond_Jdh", "lci_Jdh", "cond_fro_Jdh", "manipulability_Jdh", "lti")


def indices_at_pose(model, pose):
    ev = evaluate(model, np.asarray(pose, float)[None])
    return _record(model, ev)


def configuration_at(model, pose):
    """The closed configuration (nq,) of the engine at ``pose``."""
    return evaluate(model, np.asarray(pose, float)[None]).state.configurations[0]


def _record(model, ev):
    assert ev.status[0] == "ok", ev.problems[0]
    return {
        "cond_Jdh": ev.cond_Jdh[0],
        "lci_Jdh": ev.lci_Jdh[0],
        "cond_fro_Jdh": ev.cond_fro_Jdh[0],
        "manipulability_Jdh": ev.manipulability_Jdh[0],
        "lti": ev.lti[0],
        "Jdh": ev.Jdh[0],
        "singular_values_Jdh": ev.singular_values_Jdh[0],
        "pose": ev.state.pose[0],
        "size": model.size,
    }


def indices_at_actuators(model, q, start):
    """The indices at actuator values ``q``, closed from the configuration ``start`` (the
    same assembly as the sensitivity's; ``query(actuated=)`` walks from home and may land in
    another one)."""
    from pm_dhj.kinematics.closure import close_at_actuators

    _, pose = close_at_actuators(model, np.asarray(q, float), start)
    return indices_at_pose(model, pose)


def central(f, h):
    plus, minus = f(h), f(-h)
    return {k: (np.asarray(plus[k]) - np.asarray(minus[k])) / (2 * h) for k in plus}


@functools.lru_cache(maxsize=256)
def with_origin(urdf: Path, joint: str, part: str, k: int, delta_si: float, unit: str):
    """The URDF with ``joint``'s origin component moved by ``delta_si`` (m or rad), loaded.

    Cached: a test's poses share the same four perturbed models of a finite difference (the
    steps do not depend on the pose), and a loaded model is immutable, so that each is loaded
    once per process instead of once per pose."""
    tree = ET.parse(urdf)
    for j in tree.getroot().iter("joint"):
        if j.get("name") == joint:
            origin = j.find("origin")
            values = [float(v) for v in origin.get(part, "0 0 0").split()]
            values[k] += delta_si
            origin.set(part, " ".join(repr(float(v)) for v in values))
            break
    else:
        raise KeyError(joint)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / urdf.name
        tree.write(path)
        return pm_dhj.load(path, length_unit=unit)


def five_point(f, h):
    """The fourth-order central difference ``(8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / 12h``:
    a larger step than the plain central difference for the same truncation error, so that the
    loop closure's round-off (1e-10 model sizes) stays small against it."""
    values = {s: f(s * h) for s in (-2, -1, 1, 2)}
    return {
        k: (
            8 * (np.asarray(values[1][k]) - values[-1][k])
            - (np.asarray(values[2][k]) - values[-2][k])
        )
        / (12 * h)
        for k in values[1]
    }
