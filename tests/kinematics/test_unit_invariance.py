"""The same pose gets the same status and the same cond(J_dh) in m and in mm, on both engines:
tolerances are relative to the model's size, the singular flag is the mechanism's."""

import numpy as np
import pytest

import pm_dhj
from pm_dhj.model import load, mobility
from pm_dhj.model.generator import pm_2pus_2prs_urdf

BAND = {
    "y": [0.005],
    "z": [0.15],
    "rx": np.radians([10.0]),
    "ry": np.radians(np.linspace(33.3, 33.7, 81)),
}


@pytest.fixture(scope="module")
def band():
    return {e: pm_dhj.sweep(None, BAND, engine=e, progress=False) for e in ("generic", "analytic")}


def test_cond_jdh_is_unit_invariant_across_the_singular_band(band):
    for engine, result in band.items():
        m, mm = result.data["m"], result.data["mm"]
        assert np.array_equal(m["status"], mm["status"]), engine
        ok = m["status"] == "ok"
        # the band is in the slice: its core is a direct singularity (an OTI below 1e-4),
        # its flanks are ok up to a cond of 1e4 and more
        assert ok.sum() > 60 and np.nanmax(m["cond_Jdh"][ok]) > 1e4
        core = m["status"] == "singular"
        assert core.any() and np.nanmin(m["lti"][core]) < 1e-4
        # beyond cond 1e8 no digit of the smallest direction is right: such a pose is singular
        assert np.nanmax(m["cond_Jdh"][ok]) < 1e8 and np.nanmax(m["cond_G"][ok]) < 1e10
        rel = np.abs(mm["cond_Jdh"][ok] - m["cond_Jdh"][ok]) / m["cond_Jdh"][ok]
        assert rel.max() <= 1e-8, (engine, rel.max())


def test_both_engines_give_the_same_status_and_cond_on_the_band(band):
    for unit in ("m", "mm"):
        g, a = band["generic"].data[unit], band["analytic"].data[unit]
        assert np.array_equal(g["status"], a["status"]), unit
        ok = a["status"] == "ok"
        assert np.allclose(g["cond_Jdh"][ok], a["cond_Jdh"][ok], rtol=1e-8)


@pytest.mark.parametrize("rx", [1e-10, 1e-13, 0.0])
def test_a_pose_on_the_singular_line_is_singular_in_every_unit_and_engine(rx):
    for unit, scale in (("m", 1.0), ("mm", 1e3)):
        for engine in ("generic", "analytic"):
            model = pm_dhj.make_engine(engine, unit)
            ev = pm_dhj.evaluate(model, np.array([[0, 0, 0.15 * scale, rx, 0.3, 0]]))
            assert ev.status[0] == "singular", (unit, engine, ev.cond_Jdh[0])


def test_a_large_model_closes_alike_in_m_and_mm(tmp_path):
    path = tmp_path / "big.urdf"
    path.write_text(pm_2pus_2prs_urdf(ra=0.6, rb=1.35, l=2.061, home_z=0.45))
    big_m, big_mm = load(path), load(path, "mm")
    assert mobility(big_m, big_m.q_home) == mobility(big_mm, big_mm.q_home) == 4
    poses = np.array(
        [[0, y, 0.45, rx, ry, 0] for y in (0.0, 0.03) for rx in (0.1, 0.4) for ry in (-0.5, 0.2)]
    )
    ev_m = pm_dhj.evaluate(big_m, poses)
    ev_mm = pm_dhj.evaluate(big_mm, poses * [1e3, 1e3, 1e3, 1, 1, 1])
    assert np.array_equal(ev_m.status, ev_mm.status) and (ev_m.status == "ok").sum() >= 4
    ok = ev_m.status == "ok"
    assert np.allclose(ev_m.cond_Jdh[ok], ev_mm.cond_Jdh[ok], rtol=1e-9)


def test_the_unit_free_inverse_jacobian_has_the_same_singular_values_in_m_and_mm():
    from pm_dhj.dhj.forward_jacobian import singular_values, unit_free_inverse_jacobian

    poses = np.array([[0, 0.01, 0.15, 0.3, -0.4, 0], [0, -0.02, 0.12, 0.6, 0.2, 0]])
    m, mm = pm_dhj.Pm2PUS2PRS(), pm_dhj.Pm2PUS2PRS().in_unit("mm")
    gt_m = m.evaluate(poses).inverse_jacobian_t
    gt_mm = mm.evaluate(poses * [1e3, 1e3, 1e3, 1, 1, 1]).inverse_jacobian_t
    sv_m = singular_values(unit_free_inverse_jacobian(gt_m, np.full(2, m.ra)))
    sv_mm = singular_values(unit_free_inverse_jacobian(gt_mm, np.full(2, mm.ra)))
    assert np.allclose(sv_m, sv_mm, rtol=1e-10)
    assert not np.allclose(singular_values(gt_m), singular_values(gt_mm), rtol=1e-3)
