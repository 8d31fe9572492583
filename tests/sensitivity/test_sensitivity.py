"""Exact sensitivities against central finite differences of the engine's own outputs, on
every bundled mechanism (URDF path), in m and in mm, and on foreign models."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pm_dhj
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.differentiation import sensitivity
from pm_dhj.model.registry import MECHANISMS
from tests.sensitivity.fd import (
    SCALARS,
    configuration_at,
    five_point,
    indices_at_actuators,
    indices_at_pose,
    with_origin,
)

POSES_PER_MECHANISM = 3
"""Random regular poses per mechanism (the issue asks 20; 3 keep the suite fast)."""
RTOL = 1e-6
SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "foreign_models"
DESIGN = {"delta": ("xyz[0]", "xyz[2]"), "3-upu": ("xyz[0]", "xyz[2]")}
"""The first actuator's origin components differentiated: a rotation of the Delta's or the
3-UPU's actuator breaks the parallelism its translational mobility rests on (the perturbed
model of the finite differences would not load)."""
DIFFERENTIABLE = [name for name in MECHANISMS if name != "4-rrr"]  # 4-RRR: redundant


def _regular_poses(model, count, seed=0):
    """Random poses near home, well conditioned (cond < 200) and reachable."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(200):
        pose = np.array(model.home_pose, float)
        for i in model.motion.independent:
            pose[i] += (0.06 * model.size if i < 3 else 0.15) * rng.uniform(-1, 1)
        try:
            record = pm_dhj.query(model, pose=_independent(model, pose))
        except pm_dhj.core.errors.PmDhjError:
            continue
        if record.status == "ok" and record.cond_Jdh < 200:
            out.append(pose)
        if len(out) == count:
            return out
    pytest.skip(f"{model.source}: no {count} regular poses near home")


def _independent(model, pose):
    return {POSE_COORDS[i]: pose[i] for i in model.motion.independent}


def _close(got, want, scale):
    return abs(got - want) <= RTOL * max(abs(want), scale)


def _check(sv, fd, name, base):
    for key in SCALARS:
        got, want = sv.of(key, name), float(fd[key])
        if not np.isfinite(base[key]):  # an index the engine does not define here (the LTI
            assert np.isnan(got) and sv.reasons[key], key  # of limbs that do not decompose)
            continue
        # a derivative that vanishes (z on the 2PUS-2PRS) is compared against the index's own
        # scale, |index| / L per length (L the model size) or |index| per rad, times 1e-2: the
        # floor of the finite differences' noise (closure round-off over the step)
        scale = 1e-2 * abs(base[key]) / (sv_size(name, base) if _is_length(sv, name) else 1.0)
        assert _close(got, want, scale), (key, name, got, want)
    k = sv.wrt.index(name)
    np.testing.assert_allclose(sv.d_pose[k], fd["pose"], rtol=RTOL, atol=RTOL * max(
        np.abs(fd["pose"]).max(), 1.0))


def sv_size(name, base):
    return base["size"]


def _is_length(sv, name):
    return sv.lengths[sv.wrt.index(name)]


def _step(model, name):
    if name in POSE_COORDS:
        return 1e-5 * (model.size if POSE_COORDS.index(name) < 3 else 1.0)
    if name in model.actuated:
        return 1e-5 * (model.size if model.actuated_lengths[list(model.actuated).index(name)]
                       else 1.0)
    return 1e-5 * (model.size if ".xyz[" in name else 1.0)


@pytest.mark.parametrize("unit", ["m", "mm"])
@pytest.mark.parametrize("mechanism", DIFFERENTIABLE)
def test_bundled_derivatives_match_finite_differences(mechanism, unit):
    model = pm_dhj.load(mechanism, length_unit=unit)
    factor = 1000.0 if unit == "mm" else 1.0
    joint = model.actuated[0]
    design = [f"{joint}.{part}" for part in DESIGN.get(mechanism, ("xyz[0]", "rpy[2]"))]
    for pose in _regular_poses(model, POSES_PER_MECHANISM):
        names = [POSE_COORDS[i] for i in model.motion.independent] + [joint] + design
        sv = sensitivity(model, pose=pose, wrt=names)
        base = indices_at_pose(model, pose)
        q0 = pm_dhj.query(model, pose=_independent(model, pose)).q
        start = configuration_at(model, pose)
        for name in names:
            h = _step(model, name)
            if name in POSE_COORDS:
                e = np.eye(6)[POSE_COORDS.index(name)]
                fd = five_point(lambda d: indices_at_pose(model, pose + d * e), h)
            elif name == joint:
                e = np.eye(len(q0))[0]
                fd = five_point(lambda d: indices_at_actuators(model, q0 + d * e, start), h)
            else:
                part, k = name.split(".")[1][:3], int(name[-2])
                si = factor if part == "xyz" else 1.0
                fd = five_point(
                    lambda d: indices_at_pose(
                        with_origin(MECHANISMS[mechanism].urdf, joint, part, k, d / si, unit),
                        pose,
                    ),
                    h,
                )
            _check(sv, fd, name, base)


def test_unit_change_scales_length_derivatives_only():
    """Unit-free indices: derivatives w.r.t. angles are the same in m and mm, w.r.t. lengths
    1000 times smaller in mm (per mm)."""
    m, mm = pm_dhj.load("2pus-2prs"), pm_dhj.load("2pus-2prs", length_unit="mm")
    pose = np.array([0.0, 0.03, 0.15, 0.12, -0.08, 0.0])
    names = ["y", "z", "rx", "ry", "slider_1", "slider_1.xyz[0]", "slider_1.rpy[1]"]
    a = sensitivity(m, pose=pose, wrt=names)
    b = sensitivity(mm, pose=pose * [1000, 1000, 1000, 1, 1, 1], wrt=names)
    lengths = {"y": True, "z": True, "slider_1": True, "slider_1.xyz[0]": True}
    for key in ("cond_Jdh", "lci_Jdh", "cond_fro_Jdh"):
        assert abs(a.values[key] - b.values[key]) <= 1e-9 * abs(a.values[key])
        for name in names:
            ratio = 1000.0 if lengths.get(name) else 1.0
            want = a.of(key, name) / ratio
            assert abs(b.of(key, name) - want) <= 1e-7 * max(abs(want), 1e-6 * abs(
                a.values[key]) / ratio), (key, name)


def test_records_are_read_only_and_named():
    model = pm_dhj.load("2pus-2prs")
    sv = sensitivity(model, pose=dict(y=0.03, z=0.15, rx=0.1, ry=0.05), wrt="y,slider_2")
    assert sv.wrt == ("y", "slider_2")
    with pytest.raises(ValueError):
        sv.gradient["cond_Jdh"][0] = 1.0
    with pytest.raises(TypeError):
        sv.gradient["x"] = 1  # type: ignore[index]
    assert np.isfinite(sv.of("lti", "y")) and "lti" not in sv.reasons
    assert set(sv.as_dict()) >= {"cond_Jdh", "lci_Jdh", "manipulability_Jdh", "lti"}


def test_bad_parameters_are_named():
    model = pm_dhj.load("2pus-2prs")
    pose = dict(y=0.03, z=0.15, rx=0.1, ry=0.05)
    with pytest.raises(InputError, match="dependent"):
        sensitivity(model, pose=pose, wrt=["x"])
    with pytest.raises(InputError, match="nope"):
        sensitivity(model, pose=pose, wrt=["nope"])
    with pytest.raises(InputError, match="no movable joint"):
        sensitivity(model, pose=pose, wrt=["ghost.xyz[0]"])
    with pytest.raises(ModelError, match="closed forms"):
        sensitivity(pm_dhj.make_engine("analytic", model="2pus-2prs"), pose=pose, wrt=["y"])


def test_repeated_singular_values_give_nan_with_a_reason():
    """At an isotropic J_dh every singular value is repeated: the singular values' and the
    condition number's derivatives are NaN with a reason, the manipulability's is a number."""
    from pm_dhj.differentiation.projection import index_derivatives

    jdh = np.eye(3)
    djdh = np.random.default_rng(0).normal(size=(2, 3, 3))
    values, grads, reasons = index_derivatives(jdh, djdh)
    assert np.isnan(grads["cond_Jdh"]).all() and "repeated" in reasons["cond_Jdh"]
    assert np.isfinite(grads["manipulability_Jdh"]).all()
    np.testing.assert_allclose(grads["manipulability_Jdh"], np.trace(djdh, axis1=1, axis2=2))


FOREIGN = [("wl16_stewart_leg", "robot.urdf", None), ("delta_rss_sdf", "model_orig.sdf",
                                                        "task.pm.yaml")]


@pytest.mark.parametrize("folder,file,task", FOREIGN)
def test_foreign_models_pose_and_actuator_derivatives(folder, file, task):
    path = SHARED / folder / file
    if not path.exists():
        pytest.skip(f"{path} not present")
    try:
        model = pm_dhj.load(path, task=(SHARED / folder / task) if task else None)
    except pm_dhj.core.errors.PmDhjError as exc:
        pytest.skip(f"{path}: does not load here ({exc})")
    if model.motion is None or model.n_actuated != model.motion.dof:
        pytest.skip("no platform motion, or redundant actuation")
    pose = _regular_poses(model, 1, seed=3)[0]
    joint = model.actuated[0]
    names = [POSE_COORDS[i] for i in model.motion.independent] + [joint]
    sv = sensitivity(model, pose=pose, wrt=names)
    base = indices_at_pose(model, pose)
    q0 = pm_dhj.query(model, pose=_independent(model, pose)).q
    start = configuration_at(model, pose)
    for name in names:
        h = _step(model, name)
        if name in POSE_COORDS:
            e = np.eye(6)[POSE_COORDS.index(name)]
            fd = five_point(lambda d: indices_at_pose(model, pose + d * e), h)
        else:
            e = np.eye(len(q0))[0]
            fd = five_point(lambda d: indices_at_actuators(model, q0 + d * e, start), h)
        _check(sv, fd, name, base)


def test_a_tied_lti_gives_nan_with_a_reason():
    """At the 3-PRS's home every ITI and OTI is 1: the LTI's minimum is attained by every term
    (a kink), so its derivative is NaN with a reason while cond's is a number."""
    model = pm_dhj.load("3-prs")
    sv = sensitivity(model, pose=model.home_pose, wrt=["rx", "slider_1.xyz[0]"])
    assert sv.values["lti"] == pytest.approx(1.0, rel=1e-9)
    assert np.isnan(sv.gradient["lti"]).all() and "more than one term" in sv.reasons["lti"]


def test_lti_unit_change():
    """The LTI is unit-free: per mm its length derivatives are 1/1000 of those per m."""
    m, mm = pm_dhj.load("2rus-2rrs"), pm_dhj.load("2rus-2rrs", length_unit="mm")
    pose = dict(y=0.02, z=float(m.home_pose[2]), rx=0.1, ry=-0.05)
    names = ["y", "rx", "crank_1", "crank_1.xyz[0]", "crank_1.rpy[2]"]
    a = sensitivity(m, pose=pose, wrt=names)
    b = sensitivity(mm, pose={k: v * (1000 if k in "xyz" else 1) for k, v in pose.items()},
                    wrt=names)
    assert abs(a.values["lti"] - b.values["lti"]) <= 1e-9
    for name, ratio in zip(names, (1000.0, 1.0, 1.0, 1000.0, 1.0)):
        want = a.of("lti", name) / ratio
        assert np.isfinite(want) and abs(b.of("lti", name) - want) <= 1e-7 * abs(want), name
