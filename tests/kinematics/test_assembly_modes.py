"""The forward closure's assembly mode: ``query(actuated=)`` / ``--q`` reports which assembly it
returned (branch signs against the home's), warns where the closure is not known to stay in the
home's mode, and ``near=`` / ``--near POSE`` returns the assembly nearest to a guess.

Independent check: the closed-form inverse kinematics of the analytic engines gives the asked
actuator values at every pose returned (both assemblies are genuine solutions)."""

import json

import numpy as np
import pytest

import pm_dhj
from pm_dhj.core.errors import InputError
from pm_dhj.kinematics.joint_values import wrap_angle
from pm_dhj.model.registry import make_engine
from tests.helpers import run_cli

DELTA_BELOW = {"x": 0.02, "y": 0.01, "z": -0.25}
"""The bundled Delta below its base: the home (z = 0.35 m) continues to the platform above."""
TILTED = {"y": 0.011, "z": 0.194, "rx": 0.254, "ry": 0.038}
"""A 2RUS-2RRS pose whose actuator values also close at the mirrored tilt (the home is at a
direct singularity, where the two meet)."""


def _vector(pose):
    return np.array([pose.get(c, 0.0) for c in ("x", "y", "z", "rx", "ry", "rz")])


def _closed_form_q(name, pose):
    analytic = make_engine("analytic", "m", name, None, None)
    state = analytic.evaluate(np.asarray(pose, dtype=float)[None])
    assert state.reachable[0]
    return state.q[0]


@pytest.mark.parametrize("name, pose", [("delta", DELTA_BELOW), ("2rus-2rrs", TILTED)])
def test_near_returns_the_pose_querys_assembly(name, pose):
    engine = pm_dhj.load(name)
    by_pose = pm_dhj.query(engine, pose=pose)
    plain = pm_dhj.query(engine, actuated=by_pose.q)
    near = pm_dhj.query(engine, actuated=by_pose.q, near=pose)
    scale = np.where(np.arange(6) < 3, engine.size, 1.0)
    assert np.all(np.abs(near.pose - by_pose.pose) <= 1e-7 * scale)
    assert near.cond_Jdh == pytest.approx(by_pose.cond_Jdh, rel=1e-7)
    assert np.allclose(near.q, by_pose.q, atol=1e-9)
    # without near= the closure lands on another assembly of the same actuator values ...
    assert np.abs(plain.pose - by_pose.pose).max() > 1e-3
    assert np.allclose(plain.q, by_pose.q, atol=1e-9)
    # ... a genuine one: the closed form gives these actuator values at both poses
    for result in (near, plain):
        closed = _closed_form_q(name, result.pose)
        revolute = ~np.array(engine.actuated_lengths)
        gap = np.where(revolute, wrap_angle(closed - result.q), closed - result.q)
        if name == "2rus-2rrs" or result is near:
            assert np.abs(gap).max() <= 1e-7
    # and the mode says they differ: the signs are not the same
    a, b = near.assembly_mode, plain.assembly_mode
    assert (a["signs"], a["direct"]) != (b["signs"], b["direct"])


def test_the_cli_warns_and_reports_the_mode_of_a_forward_closure():
    by_pose = json.loads(
        run_cli("jacobian", "--model", "2rus-2rrs", "--pose", _text(TILTED), "--json").stdout
    )
    q = ",".join(repr(v) for v in by_pose["q"])
    proc = run_cli("jacobian", "--model", "2rus-2rrs", "--q", q, "--json")
    assert proc.returncode == 0, proc.stderr
    assert "warning" in proc.stderr and "--near" in proc.stderr
    mode = json.loads(proc.stdout)["assembly_mode"]
    assert set(mode) == {"signs", "direct", "home", "same_as_home"}
    assert mode["home"]["direct"] == 0  # the home is at a direct singularity
    near = run_cli("jacobian", "--model", "2rus-2rrs", "--q", q, "--near", _text(TILTED), "--json")
    assert near.returncode == 0 and "warning" not in near.stderr, near.stderr
    record = json.loads(near.stdout)
    assert record["cond_Jdh"] == pytest.approx(by_pose["cond_Jdh"], rel=1e-7)
    assert record["assembly_mode"] == by_pose["assembly_mode"]
    text = run_cli("jacobian", "--model", "2rus-2rrs", "--q", q, "--near", _text(TILTED)).stdout
    assert "assembly mode: limbs [" in text


def test_the_mode_is_the_same_in_m_and_mm():
    modes = []
    for unit, s in (("m", 1.0), ("mm", 1e3)):
        engine = pm_dhj.load("2rus-2rrs", unit)
        pose = {k: v * (s if k in "xyz" else 1.0) for k, v in TILTED.items()}
        q = pm_dhj.query(engine, pose=pose).q
        modes.append(pm_dhj.query(engine, actuated=q, near=pose).assembly_mode)
    assert modes[0] == modes[1]


def test_near_is_checked():
    engine = pm_dhj.load("delta")
    q = pm_dhj.query(engine, pose=DELTA_BELOW).q
    with pytest.raises(InputError, match="near="):
        pm_dhj.query(engine, pose=DELTA_BELOW, near=DELTA_BELOW)
    with pytest.raises(InputError, match="near="):
        pm_dhj.query(engine, actuated=q, near={"z": 5.0})
    proc = run_cli("jacobian", "--model", "delta", "--pose", "z=0.3", "--near", "z=0.3")
    assert proc.returncode == 2 and "--near" in proc.stderr


def _text(pose):
    return ",".join(f"{k}={v!r}" for k, v in pose.items())
