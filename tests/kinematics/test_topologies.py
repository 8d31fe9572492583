"""Every topology the generic path accepts: the screw-free J_a against the screw layer on every
bundled model, loops inside limbs (the Delta's parallelograms), redundant actuation (4-RRR),
a loop joining two limbs (Gepetto's robot_delta, with a task sidecar), the load-time ranks
against the evaluation's, and one-line ModelErrors for mechanisms that cannot work."""

import json

import numpy as np
import pytest

import pm_dhj
from pm_dhj.cli import main
from pm_dhj.dhj.enumerate import candidate_rows
from pm_dhj.kinematics.closure import close_at_actuators
from pm_dhj.kinematics.loop_jacobian import screw_free_at
from pm_dhj.kinematics.screws import screw_reference
from pm_dhj.model import MECHANISMS
from tests.helpers import DATA, GEPETTO, needs_gepetto
from tests.kinematics.test_mechanisms import random_poses

RPR = DATA / "planar" / "pm_3rpr.urdf"
GEPETTO_DELTA = GEPETTO / "robot_delta" / "robot.urdf"
MM = np.array([1e3, 1e3, 1e3, 1, 1, 1])


@pytest.mark.parametrize("name", list(MECHANISMS))
@pytest.mark.parametrize("unit", ["m", "mm"])
def test_screw_free_forward_jacobian_equals_the_screw_layers(name, unit):
    clm = pm_dhj.load(MECHANISMS[name].urdf, unit)
    poses = random_poses(name, np.random.default_rng(21), 8) * (MM if unit == "mm" else 1)
    ev = pm_dhj.evaluate(clm, poses)
    ok = ev.status == "ok"
    assert ok.sum() >= 6 and clm.jacobian_source == "screws"
    free = screw_free_at(clm, ev.state.configurations[ok]).Ja
    scale = np.abs(ev.Ja[ok]).max(axis=(1, 2))
    assert np.max(np.abs(free - ev.Ja[ok]).max(axis=(1, 2)) / scale) <= 1e-8


@needs_gepetto
@pytest.mark.parametrize("path", [m.urdf for m in MECHANISMS.values()] + [RPR, GEPETTO_DELTA])
def test_load_time_ranks_equal_the_evaluations(path):
    clm = pm_dhj.load(path)
    assert clm.loop_freedoms.platform == clm.motion.dof
    ev = pm_dhj.evaluate(clm, clm.home_pose[None] + 1e-3 * clm.size * np.eye(6)[[0]] * 0)
    rows = ev.GT[0].shape[0]
    assert rows == clm.n_actuated + 6 - clm.motion.dof
    if clm.limbs is not None:
        ref = screw_reference(clm)
        span = sum(ref.counts) if ref.basis is None else ref.basis.shape[1]
        assert span == 6 - clm.loop_freedoms.platform


def test_the_deltas_parallelograms_are_internal_loops_of_its_limbs():
    clm = pm_dhj.load(MECHANISMS["delta"].urdf)
    assert [lb.internal_loops for lb in clm.limbs] == [(f"parallelogram_{k}",) for k in (1, 2, 3)]
    assert screw_reference(clm).freedoms == (4, 4, 4)  # 6 joints, a planar 4R loop (rank 2)
    assert screw_reference(clm).basis is not None  # six couples spanning three: over-constrained


def test_redundant_actuation_has_the_inverse_form(capsys):
    clm = pm_dhj.load(MECHANISMS["4-rrr"].urdf)
    pose = np.array([0.01, -0.02, 0, 0, 0, np.radians(5)])
    at = pm_dhj.query(clm, pose=pose)
    assert at.GT.shape == (7, 6) and at.Ja.shape == (6, 4) and at.Jdh.shape == (3, 4)
    assert at.form == "inverse" and at.Jdh_inverse.shape == (4, 3)
    assert np.allclose(at.Jdh @ at.Jdh_inverse, np.eye(3), atol=1e-12)
    # J_dh^-1 = G_a^T T (S V_p T)^-1 built independently from G^T
    _, _, vh = np.linalg.svd(at.GT[4:])
    t = vh[3:].T
    svp = at.S @ pm_dhj.core.spatial.point_velocity_matrix(at.points[None])[0]
    assert np.allclose(at.GT[:4] @ t @ np.linalg.inv(svp @ t), at.Jdh_inverse, atol=1e-10)
    sv = np.linalg.svd(at.Jdh_inverse, compute_uv=False)
    assert np.isclose(sv[0] / sv[-1], at.cond_Jdh, rtol=1e-10)
    main(["jacobian", "--model", "4-rrr", "--pose", "x=0.01,y=-0.02,rz=5deg", "--json"])
    record = json.loads(capsys.readouterr().out)
    assert record["form"] == "inverse" and np.isclose(record["cond_Jdh"], at.cond_Jdh)
    square = pm_dhj.query(pm_dhj.load(MECHANISMS["3-rrr"].urdf), pose=pose)
    assert square.form == "direct" and square.Jdh_inverse is None


@pytest.fixture(scope="module")
def gepetto():
    return pm_dhj.load(GEPETTO_DELTA)


@needs_gepetto
def test_a_loop_joining_two_limbs_falls_back_to_the_screw_free_path(gepetto):
    assert gepetto.limbs is None and "reaches the platform 2 times" in gepetto.limb_note
    assert gepetto.jacobian_source == "loop-constraints"
    fr = gepetto.loop_freedoms
    assert (fr.freedoms, fr.platform, fr.idle) == (5, 2, 3)  # three coaxial joint pairs idle


@needs_gepetto
def test_gepetto_delta_forward_jacobian_matches_the_forward_closure(gepetto):
    pose = gepetto.home_pose + [0, 0.002, 0.003, 0, 0, 0]  # home is at the workspace's edge
    at = pm_dhj.query(gepetto, pose=pose)
    assert at.status == "ok" and np.isfinite(at.cond_Jdh) and at.GT.shape == (6, 6)
    h, columns = 1e-6, []
    q0 = pm_dhj.kinematics.batched.close_at_pose(gepetto, at.pose, gepetto.q_home)[0]
    for k in range(2):
        step = h * np.eye(2)[k]
        ends = [close_at_actuators(gepetto, at.q + s * step, q0)[1] for s in (1, -1)]
        columns.append((ends[0] - ends[1]) / (2 * h))
    fd = np.array(columns).T
    assert np.allclose(at.Ja[:3], fd[:3], atol=1e-6 * np.abs(at.Ja).max())  # v of the centre
    assert np.abs(at.Ja[3:]).max() < 1e-9 * np.abs(at.Ja).max()  # the effector only translates
    mm = pm_dhj.load(GEPETTO_DELTA, "mm")
    pose_mm = at.pose * MM
    assert np.isclose(pm_dhj.query(mm, pose=pose_mm).cond_Jdh, at.cond_Jdh, rtol=1e-8)


@needs_gepetto
def test_screw_free_constraint_basis_is_smooth_along_a_line(gepetto):
    poses = np.tile(gepetto.home_pose, (21, 1))
    poses[:, 1] += np.linspace(-0.004, 0.004, 21)
    poses[:, 2] += 0.003
    ev = pm_dhj.evaluate(gepetto, poses)
    assert np.all(ev.status == "ok")
    rows = ev.GT[:, 2:]
    jumps = np.abs(np.diff(rows, axis=0)).max(axis=(1, 2))
    assert jumps.max() < 10 * np.median(jumps) + 1e-12
    assert np.abs(np.einsum("nij,njk->nik", rows, ev.Ja)).max() < 1e-9


@pytest.mark.parametrize("name", ["3-rrr", "delta"])
def test_over_constrained_bases_have_no_flips_along_a_line(name):
    clm = pm_dhj.load(MECHANISMS[name].urdf)
    poses = np.tile(clm.home_pose, (31, 1))
    poses[:, 0] += np.linspace(-0.04, 0.04, 31)
    ev = pm_dhj.evaluate(clm, poses)
    rows = ev.GT[ev.status == "ok", 3:]
    assert len(rows) == 31 and np.abs(np.diff(rows, axis=0)).max() < 1e-9  # constant span


def _variant(tmp_path, *swaps):
    text = RPR.read_text()
    for old, new, count in swaps:
        assert old in text
        text = text.replace(old, new, count)
    path = tmp_path / "variant.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "swaps, words",
    [
        (  # every loop closes onto the base: nothing holds the platform
            [('<pm:frame link="platform"', '<pm:frame link="base"', 3)],
            ["mobility at the home configuration", "'platform' has 6 DoF", "TxTyRz has 3"],
        ),
        (  # the limbs allow TxTyRz, not TxTyRx
            [('motion="TxTyRz"', 'motion="TxTyRx"', 1)],
            ["no independent TxTyRx components", "rank 2 of 3", "suggest TxTyRz"],
        ),
        (  # limb 3 closes onto the base: its actuator no longer moves the platform
            [
                ('<pm:frame link="platform" xyz="0.19', '<pm:frame link="base" xyz="0.19', 1),
            ],
            ["actuated joints (p_1, p_2, p_3) do not control the motion", "1 DoF still move"],
        ),
    ],
)
def test_mechanisms_that_cannot_work_are_one_line_model_errors(tmp_path, swaps, words):
    path = _variant(tmp_path, *swaps)
    with pytest.raises(pm_dhj.ModelError) as info:
        pm_dhj.load(path)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message
    for word in words:
        assert word in message, (word, message)


def test_a_translational_ring_enumerates_its_centroid_rows():
    delta = MECHANISMS["delta"].closed_form()
    ev = pm_dhj.evaluate(delta, (delta.home_pose + [0.01, -0.02, 0, 0, 0, 0])[None])
    rows = [text for text, _ in candidate_rows(ev.state.points[0], delta.motion)]
    assert any(text.count(",") == 2 for text in rows) and len(rows) >= 3  # e.g. z@(1,2,3)
    two = [text for text, _ in candidate_rows(ev.state.points[0], delta.motion, largest=2)]
    assert len(two) < 3  # singles and pairs alone cannot make a square selection here
