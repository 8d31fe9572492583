"""MJCF input: Pinocchio's MJCF loops give the URDF's results; bad files are one-line errors."""

import re

import numpy as np
import pytest

from pm_dhj.cli import main
from pm_dhj.core.errors import ModelError
from pm_dhj.dhj.evaluate import evaluate, query
from pm_dhj.model import load
from pm_dhj.model.registry import BUNDLED_MJCF, BUNDLED_MODEL, generate
from tests.helpers import assert_text_close, random_poses

MM = np.r_[1000.0, 1000.0, 1000.0, 1.0, 1.0, 1.0]


def test_committed_mjcf_equals_the_generator():
    assert_text_close(generate("2pus-2prs", "mjcf"), BUNDLED_MJCF.read_text())
    assert "<connect" in BUNDLED_MJCF.read_text() and 'type="free"' in BUNDLED_MJCF.read_text()


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_mjcf_gives_the_urdfs_results(unit):
    poses = random_poses(np.random.default_rng(3), 40) * (MM if unit == "mm" else 1.0)
    urdf = evaluate(load(BUNDLED_MODEL, unit), poses)
    mjcf = evaluate(load(BUNDLED_MJCF, unit), poses)
    assert np.array_equal(urdf.status, mjcf.status) and (urdf.status == "ok").sum() > 30
    ok = urdf.status == "ok"
    for key in ("GT", "Jdh", "cond_Jdh", "cond_G"):
        a, b = getattr(urdf, key)[ok], getattr(mjcf, key)[ok]
        assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(a)), key
    assert np.allclose(
        urdf.state.q[ok], mjcf.state.q[ok], rtol=0, atol=1e-10 * (MM[0] if unit == "mm" else 1)
    )


def test_mjcf_model_reads_loops_actuators_and_custom_task():
    clm = load(BUNDLED_MJCF)
    assert [lp.name for lp in clm.loops] == ["sph_1", "sph_2", "sph_3", "sph_4"]
    assert clm.actuated == ("slider_1", "slider_2", "slider_3", "slider_4")
    assert clm.motion.name == "TyTzRxRy" and clm.point_names == ("B1", "B2", "B3", "B4")
    assert clm.mobility == 4 and np.allclose(clm.home_pose, [0, 0, 0.15, 0, 0, 0])


def _variant(tmp_path, old, new):
    text = BUNDLED_MJCF.read_text()
    assert old in text
    path = tmp_path / "variant.xml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('body2="platform"', 'body2="plateau"', "loop 'sph_1' names 'plateau', which is no body"),
        ("<equality>", "<equality_off>", "no loop closure"),
        ('joint="slider_1"', 'joint="slider_9"', "slider_9"),
        ('name="pm:platform"', 'name="pm:plat"', "pm:platform"),
        ('name="pm:home" data="0 0 0.15', 'name="pm:home" data="0 0 zz', "pm:home"),
        ('name="pm:motion" data="TyTzRxRy"', 'name="pm:motion" data="TxTyTz"', "TxTyTz"),
    ],
)
def test_bad_mjcf_is_a_model_error(tmp_path, old, new, message):
    path = _variant(tmp_path, old, new)
    if old == "<equality>":
        path.write_text(path.read_text().replace("</equality>", "</equality_off>"))
    with pytest.raises(ModelError, match=message):
        load(path)


def test_cli_takes_the_mjcf_like_a_urdf(capsys):
    assert (
        main(["jacobian", "--model", str(BUNDLED_MJCF), "--pose", "z=150mm,rx=20deg,ry=-30deg"])
        == 0
    )
    out = capsys.readouterr().out
    printed = float(re.search(r"cond\(J_dh\) = (\S+)", out).group(1))
    pose = {"z": 0.15, "rx": np.radians(20), "ry": np.radians(-30)}
    assert printed == pytest.approx(query(load(BUNDLED_MODEL), pose).cond_Jdh, rel=1e-5)
