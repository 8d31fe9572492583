"""Every bundled mechanism's declared design parameters (``pm_dhj.model.registry``): the exact
derivatives (the generator's placements in dual numbers, chained with the loops) against
five-point central differences computed here, by regenerating the URDF with the parameter moved by
+-h, reloading it and querying ``cond(J_dh)`` (and LCI) at the same poses.

Default: 3 random regular poses per mechanism; ``PM_DHJ_LONG_TESTS=1``: 20. The model loaded
in mm gives the derivative per mm of a length (1/1000 of the per-m one: checked against the
same differences) and the same number for an angle.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

import pm_dhj
from pm_dhj.core.errors import ModelError
from pm_dhj.differentiation import sensitivity
from pm_dhj.model.registry import MECHANISMS

RTOL = 1e-6
N_POSES = 20 if os.environ.get("PM_DHJ_LONG_TESTS") else 3
KEYS = ("cond_Jdh", "lci_Jdh")
# physically inert parameters (their exact derivative is 0; the differences are round-off)
INERT = {("2pus-2prs", "home_z"), ("2rus-2rrs", "home_z"), ("3-prs", "home_z"),
         ("3-rps", "home_z"), ("6-ups", "home_z"), ("delta", "w"), ("delta", "home_z"),
         ("3-upu", "home_z")}
DIFFERENTIATED = [n for n in MECHANISMS if n != "4-rrr"]


def _load(tmp: Path, name: str, unit: str = "m", **design: float):
    mech = MECHANISMS[name]
    path = Path(tempfile.mkdtemp(dir=tmp)) / mech.urdf_name
    path.write_text(mech.generate(**design))
    return pm_dhj.load(path, length_unit=unit)


def _poses(model, rng, n):
    """``n`` random poses near home that are ``ok`` (regular, reachable), SI."""
    home = np.array(model.home_pose, float)
    free = np.isin(np.arange(6), model.motion.independent)
    size = model.size
    out = []
    while len(out) < n:
        step = rng.uniform(-1, 1, 6) * np.r_[[0.04 * size] * 3, [0.06] * 3] * free
        pose = home + step
        ev = pm_dhj.evaluate(model, pose[None])
        if str(ev.status[0]) == "ok" and float(ev.cond_Jdh[0]) < 1e3:
            out.append(ev.state.pose[0])
    return np.array(out)


@pytest.mark.parametrize("name", DIFFERENTIATED)
def test_declared_parameters_match_central_differences_of_the_regenerated_urdf(name, tmp_path):
    mech = MECHANISMS[name]
    base = {p.name: p.default for p in mech.parameters}
    model = _load(tmp_path, name)
    mm = _load(tmp_path, name, "mm")
    poses = _poses(model, np.random.default_rng(sum(map(ord, name))), N_POSES)
    wrt = list(base)
    fds = {}
    for p in mech.parameters:
        h = 1e-4 * (p.default if p.unit == "length" else 1.0)
        ev = [pm_dhj.evaluate(_load(tmp_path, name, **dict(base, **{p.name: p.default + s * h})),
                              poses) for s in (2.0, 1.0, -1.0, -2.0)]
        assert all((np.asarray(e.status) == "ok").all() for e in ev)
        f = [{k: np.asarray(getattr(e, k)) for k in KEYS} for e in ev]
        fds[p.name] = {k: (-f[0][k] + 8 * f[1][k] - 8 * f[2][k] + f[3][k]) / (12 * h)
                       for k in KEYS}  # five-point central stencil
    worst = {}
    for i, pose in enumerate(poses):
        sv = sensitivity(model, pose=pose, wrt=wrt, indices=KEYS)
        svmm = sensitivity(mm, pose=np.r_[pose[:3] * 1e3, pose[3:]], wrt=wrt, indices=KEYS)
        for p in mech.parameters:
            length = p.unit == "length"
            assert sv.lengths[wrt.index(p.name)] == length
            for key in KEYS:
                want = float(fds[p.name][key][i])
                value = float(sv.values[key])
                scale = p.default if length else 1.0
                floor = 1e-6 * value / scale if (name, p.name) in INERT else 0.0
                for got, factor in ((sv.of(key, p.name), 1.0),
                                    (svmm.of(key, p.name), 1e-3 if length else 1.0)):
                    assert np.isfinite(got), (p.name, key, sv.reasons)
                    err = abs(got - want * factor)
                    assert err <= RTOL * abs(want * factor) + floor * factor, \
                        (name, p.name, key, got, want * factor)
                    rel = err / max(abs(want * factor), 1e-300)
                    if (name, p.name) not in INERT:
                        worst[p.name] = max(worst.get(p.name, 0.0), rel)
    print(name, {k: f"{v:.1e}" for k, v in worst.items()})


def test_an_inert_parameter_has_a_zero_derivative():
    """The Delta's parallelogram width does not change its kinematics: exactly 0, not NaN."""
    model = pm_dhj.load("delta")
    pose = np.array(model.home_pose, float) + [0.01, 0.012, 0.005, 0, 0, 0]
    sv = sensitivity(model, pose=pose, wrt=["w", "l2"], indices=["cond_Jdh"])
    assert abs(sv.of("cond_Jdh", "w")) <= 1e-9 * abs(sv.of("cond_Jdh", "l2"))


def test_redundant_actuation_is_refused(tmp_path):
    with pytest.raises(ModelError, match="redundant actuation"):
        sensitivity(pm_dhj.load("4-rrr"), pose=pm_dhj.load("4-rrr").home_pose, wrt=["l1"])
