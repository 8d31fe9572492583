"""MJCF read as MuJoCo reads it: body and site placements of pm_dhj's Pinocchio model equal
MuJoCo's own ``mj_kinematics`` at random joint values (issue 29, item 8).

MuJoCo is the format's reference and shares no code with pm_dhj. Its copy of a file has its
mesh geoms made small spheres and its mesh, texture and height-field files dropped (foreign
models come without their meshes; placements do not depend on them). Every MJCF of the test
data is checked: ours in ``tests/data/mjcf`` and, where ``../shared/foreign_models`` exists,
every one there.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from pm_dhj.formats.mjcf_read import build_mjcf
from pm_dhj.formats.mjcf_tree import is_mjcf, prepared_tree

mujoco = pytest.importorskip("mujoco")

DATA = Path(__file__).parents[1] / "data" / "mjcf"
FOREIGN = Path(__file__).resolve().parents[2] / ".." / "shared" / "foreign_models"
TOLERANCE = 1e-9
"""Placement deviation allowed, relative to the model size (positions) or absolute (rad)."""


def ours() -> list[Path]:
    return sorted(p for p in DATA.glob("*.xml") if is_mjcf(p))


def foreign() -> list[Path]:
    if not FOREIGN.is_dir():
        return []
    return sorted(p for p in FOREIGN.glob("*/*.xml") if is_mjcf(p))


def mujoco_model(path: Path):
    """MuJoCo's model of ``path`` with meshes replaced by small spheres (no file is read but
    the MJCF itself; includes are not followed: none of the test data has one)."""
    root = etree.parse(str(path)).getroot()
    assert root.find(".//include") is None, "a file with <include>: extend this helper"
    for asset in root.findall("asset"):
        for element in list(asset):
            if element.tag in ("mesh", "hfield", "skin") or (
                element.tag == "texture" and element.get("file")
            ):
                asset.remove(element)
            elif element.tag == "material":
                element.attrib.pop("texture", None)
    for geom in root.iter("geom"):
        if geom.get("mesh") or geom.get("hfield"):
            geom.attrib.pop("mesh", None)
            geom.attrib.pop("hfield", None)
            geom.set("type", "sphere")
            geom.set("size", "0.005")
    for skin in root.iter("skin"):
        skin.getparent().remove(skin)
    return mujoco.MjModel.from_xml_string(etree.tostring(root, encoding="unicode"))


def random_qpos(mj, rng) -> np.ndarray:
    """``qpos0`` moved by random joint values (0.4 rad, 0.05 m; unit quaternions)."""
    qpos = mj.qpos0.copy()
    for j in range(mj.njnt):
        a = mj.jnt_qposadr[j]
        kind = mj.jnt_type[j]
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            qpos[a : a + 3] += rng.normal(0, 0.05, 3)
            qpos[a + 3 : a + 7] = _unit(rng.normal(0, 1, 4))
        elif kind == mujoco.mjtJoint.mjJNT_BALL:
            qpos[a : a + 4] = _unit(rng.normal(0, 1, 4))
        elif kind == mujoco.mjtJoint.mjJNT_SLIDE:
            qpos[a] += rng.normal(0, 0.05)
        else:
            qpos[a] += rng.normal(0, 0.4)
    return qpos


def _unit(v):
    return v / np.linalg.norm(v)


def pinocchio_q(mj, model, qpos) -> np.ndarray:
    """MuJoCo's ``qpos`` as Pinocchio's ``q``: joints in the same (depth-first, file) order;
    quaternions ``w x y z`` -> ``x y z w``; a named joint's ``idx_q`` is checked."""
    q = np.zeros(model.nq)
    k = 0
    for j in range(mj.njnt):
        a = mj.jnt_qposadr[j]
        kind = mj.jnt_type[j]
        name = mj.joint(j).name
        if name and model.existJointName(name):
            assert model.joints[model.getJointId(name)].idx_q == k, name
        assert k < model.nq, "Pinocchio's model has fewer joints than MuJoCo's"
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            w, x, y, z = qpos[a + 3 : a + 7]
            q[k : k + 7] = [*qpos[a : a + 3], x, y, z, w]
            k += 7
        elif kind == mujoco.mjtJoint.mjJNT_BALL:
            w, x, y, z = qpos[a : a + 4]
            q[k : k + 4] = [x, y, z, w]
            k += 4
        else:
            q[k] = qpos[a]
            k += 1
    assert k == model.nq, "Pinocchio's q is not MuJoCo's qpos joint for joint"
    return q


def model_size(mj, d) -> float:
    mujoco.mj_kinematics(mj, d)
    points = np.vstack([d.xpos, d.site_xpos]) if mj.nsite else d.xpos
    return float(np.ptp(points, axis=0).max())


def placement_deviation(path: Path, trials: int = 4, seed: int = 29) -> float:
    """Largest deviation, over ``trials`` random joint values, of every named body and site
    of pm_dhj's Pinocchio model from MuJoCo's (positions / model size, rotations in rad)."""
    model = build_mjcf(path, prepared_tree(path))[0]
    mj = mujoco_model(path)
    d = mujoco.MjData(mj)
    size = model_size(mj, d)
    data = model.createData()
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(trials):
        d.qpos[:] = random_qpos(mj, rng)
        mujoco.mj_kinematics(mj, d)
        pin.framesForwardKinematics(model, data, pinocchio_q(mj, model, d.qpos))
        targets = [
            (mj.body(b).name, d.xpos[b], d.xmat[b].reshape(3, 3), pin.FrameType.BODY)
            for b in range(1, mj.nbody)
        ] + [
            (mj.site(s).name, d.site_xpos[s], d.site_xmat[s].reshape(3, 3), None)
            for s in range(mj.nsite)
            if mj.site_bodyid[s] != 0  # the world's own sites are no frame in Pinocchio
        ]
        for name, pos, rot, kind in targets:
            if not name:
                continue
            fid = model.getFrameId(name, kind) if kind is not None else model.getFrameId(name)
            assert fid < len(model.frames), f"{path.name}: no frame {name!r}"
            frame = data.oMf[fid]
            worst = max(
                worst,
                np.abs(frame.translation - pos).max() / size,
                np.linalg.norm(pin.log3(frame.rotation.T @ rot)),
            )
    return worst


@pytest.mark.parametrize("path", ours(), ids=lambda p: p.name)
def test_our_mjcf_placements_equal_mujocos(path):
    assert placement_deviation(path) <= TOLERANCE


@pytest.mark.skipif(not FOREIGN.is_dir(), reason="../shared/foreign_models is absent")
@pytest.mark.parametrize("path", foreign(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_foreign_mjcf_placements_equal_mujocos(path):
    assert placement_deviation(path) <= TOLERANCE


def test_a_class_joint_pos_is_honoured():
    """The issue's case: a hinge whose ``pos`` comes from a class. Pinocchio alone puts the
    axis at the body origin; resolved, the body ends where MuJoCo puts it."""
    path = DATA / "fourbar_defaults.xml"
    naive = pin.buildModelFromMJCF(str(path))
    mj = mujoco_model(path)
    d = mujoco.MjData(mj)
    d.qpos[:] = mj.qpos0 + 0.3
    mujoco.mj_kinematics(mj, d)
    data = naive.createData()
    pin.framesForwardKinematics(naive, data, d.qpos.copy())
    coupler = mj.body("coupler").id
    off = np.abs(data.oMf[naive.getFrameId("coupler")].translation - d.xpos[coupler]).max()
    assert off > 1e-3  # the reason for resolving the classes ourselves
    assert placement_deviation(path) <= TOLERANCE


def anchor_deviation(path: Path) -> float:
    """Largest distance (model sizes), at ``qpos0``, of either side of every loop pm_dhj
    loads from MuJoCo's anchor of the equality (``body1``'s pose applied to ``anchor``)."""
    import pm_dhj  # noqa: PLC0415
    from pm_dhj.formats.mjcf_read import (
        home_configuration,  # noqa: PLC0415
        placed_loops,  # noqa: PLC0415
    )

    tree = prepared_tree(path)
    model, points, frames, _ = build_mjcf(path, tree)
    loops = placed_loops(path, model, tree, {"connect": points, "weld": frames})
    mj = mujoco_model(path)
    d = mujoco.MjData(mj)
    size = model_size(mj, d)
    d.qpos[:] = mj.qpos0
    mujoco.mj_kinematics(mj, d)
    data = model.createData()
    pin.forwardKinematics(model, data, home_configuration(model))
    worst = 0.0
    connects = [e for e in etree.parse(str(path)).getroot().iter("connect")]
    assert pm_dhj and len(connects) == len(points)
    for element, cm in zip(connects, loops):
        if element.get("site1"):  # each side at its own site
            truths = [d.site_xpos[mj.site(element.get(k)).id] for k in ("site1", "site2")]
        else:  # both sides at body1's anchor at qpos0
            b = mj.body(element.get("body1")).id
            anchor = np.array([float(v) for v in (element.get("anchor") or "0 0 0").split()])
            truths = [d.xpos[b] + d.xmat[b].reshape(3, 3) @ anchor] * 2
        sides = ((cm.joint1_id, cm.joint1_placement), (cm.joint2_id, cm.joint2_placement))
        for (joint, placement), truth in zip(sides, truths):
            off = np.abs((data.oMi[joint] * placement).translation - truth).max()
            worst = max(worst, off / size)
    return worst


@pytest.mark.parametrize("path", [*ours(), *foreign()], ids=lambda p: f"{p.parent.name}/{p.name}")
def test_loop_anchors_are_mujocos(path):
    if not any(True for _ in etree.parse(str(path)).getroot().iter("connect")):
        pytest.skip("no <connect>")
    assert anchor_deviation(path) <= TOLERANCE
