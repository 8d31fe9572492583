import json

import numpy as np
import pytest

from pm_dhj.cli import main
from pm_dhj.kinematics.batched import close_at_pose
from pm_dhj.model import BUNDLED_MODEL, MECHANISMS, load, locked_mobility
from pm_dhj.study.formulations import FORMULATIONS
from tests.helpers import run_cli

POSE = "y=0,z=150mm,rx=20deg,ry=-30deg"


def run_json(capsys, *args):
    assert main(list(args) + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_jacobian_json_keys_and_unit_invariance(capsys):
    m = run_json(capsys, "jacobian", "--engine", "analytic", "--pose", POSE)
    mm = run_json(capsys, "jacobian", "--engine", "analytic", "--pose", POSE, "--unit", "mm")
    for key in (
        "unit",
        "pose",
        "q",
        "GT",
        "Ja",
        "Vp",
        "S",
        "Jdh",
        "cond_G",
        "cond_Jdh",
        "singular_values_Jdh",
        "selection",
    ):
        assert key in m, key
    assert set(m["pose"]) == {"x", "y", "z", "rx", "ry", "rz"}
    assert m["unit"] == "m" and mm["unit"] == "mm"
    assert (
        np.isclose(mm["pose"]["z"], 1000 * m["pose"]["z"]) and mm["pose"]["rx"] == m["pose"]["rx"]
    )
    assert np.allclose(mm["q"], np.array(m["q"]) * 1000)
    assert np.isclose(mm["cond_Jdh"], m["cond_Jdh"], rtol=1e-9)
    assert mm["cond_G"] / m["cond_G"] > 10
    assert np.array(m["GT"]).shape == (6, 6) and np.array(m["Jdh"]).shape == (4, 4)


def test_bare_numbers_are_si_and_geometry_options(capsys):
    a = run_json(
        capsys, "jacobian", "--engine", "analytic", "--pose", "z=0.15,rx=0.3,ry=0.1,y=0.01"
    )
    b = run_json(
        capsys, "jacobian", "--engine", "analytic", "--pose", "z=150mm,rx=0.3rad,ry=0.1,y=10mm"
    )
    assert a["cond_Jdh"] == b["cond_Jdh"]
    c = run_json(capsys, "jacobian", "--engine", "analytic", "--pose", POSE, "--ra", "250mm")
    assert (
        c["cond_Jdh"]
        != run_json(capsys, "jacobian", "--engine", "analytic", "--pose", POSE)["cond_Jdh"]
    )


def test_singular_pose_reports_inf_as_null(capsys):
    r = run_json(capsys, "jacobian", "--engine", "analytic", "--pose", "y=0,z=150mm,rx=0,ry=10deg")
    assert r["singular"] is True and r["cond_Jdh"] is None and r["status"] == "singular"


def test_papers_selection_needs_allow_singular(capsys):
    paper = "z@1+y@(1,2); z@2+y@(2,3); z@3+y@(3,4); z@1+y@(1,4)"
    with pytest.raises(SystemExit) as info:
        main(["jacobian", "--engine", "analytic", "--pose", POSE, "--selection", paper])
    assert info.value.code == 2
    assert "columns v_y and v_z of S V_p coincide" in capsys.readouterr().err
    r = run_json(
        capsys,
        "jacobian",
        "--engine",
        "analytic",
        "--pose",
        POSE,
        "--selection",
        paper,
        "--allow-singular",
    )
    assert r["singular"] is True


def test_selections_command_sorted(capsys):
    r = run_json(capsys, "selections", "--engine", "analytic", "--pose", POSE)
    conds = [s["cond_Jdh"] for s in r["selections"]]
    assert conds == sorted(conds) and len(conds) > 10
    assert "y@(1,3)" in r["rows"]


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--pose", "y=0,z=150mm,rx=20dg"], "pose rx"),
        (["--pose", "y=0,zz=1"], "unknown pose coordinate 'zz'"),
        (["--pose", "y"], "not of the form name=value"),
        (["--pose", "y=0.9,z=150mm"], "limb 1"),
        (["--pose", POSE, "--selection", "z@1; z@2"], "2 rows"),
        (["--pose", POSE, "--ra", "-3"], "--ra"),
    ],
)
def test_bad_input_is_one_line_error_no_traceback(args, needle):
    proc = run_cli("jacobian", "--engine", "analytic", *args)
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pm-dhj: error:") and needle in lines[0], (
        proc.stderr
    )


def test_generic_engine_is_default_and_matches_analytic(capsys):
    gen = run_json(capsys, "jacobian", "--pose", POSE)
    ana = run_json(capsys, "jacobian", "--engine", "analytic", "--pose", POSE)
    assert gen["engine"] == "generic" and ana["engine"] == "analytic"
    assert set(gen) == set(ana)
    for key in ("GT", "Ja", "Jdh", "S", "Vp", "q"):
        assert np.allclose(gen[key], ana[key], rtol=1e-8, atol=1e-10), key
    assert np.isclose(gen["cond_Jdh"], ana["cond_Jdh"], rtol=1e-8)
    mm = run_json(capsys, "jacobian", "--engine", "generic", "--pose", POSE, "--unit", "mm")
    assert (
        np.isclose(mm["cond_Jdh"], gen["cond_Jdh"], rtol=1e-9) and mm["cond_G"] / gen["cond_G"] > 10
    )


def test_generic_engine_with_explicit_model_and_dependent_coordinate(capsys, tmp_path):

    r = run_json(
        capsys,
        "jacobian",
        "--engine",
        "generic",
        "--model",
        str(BUNDLED_MODEL),
        "--pose",
        POSE + ",x=0",
    )
    assert r["pose"]["x"] == pytest.approx(0, abs=1e-12)
    with pytest.raises(SystemExit):
        main(["jacobian", "--pose", POSE + ",x=5mm"])
    assert "x is dependent" in capsys.readouterr().err


def test_info_reports_mobility(capsys):

    info = run_json(capsys, "info", str(BUNDLED_MODEL))
    assert info["mobility"] == 4 and info["motion"] == "TyTzRxRy"
    # The bundled home (y = rx = 0) lies on the type II singular line: one DoF is left with the
    # actuators locked there, and none at a regular pose.
    assert (
        info["mobility_with_actuators_locked"] == 1
        and "parallel singularity" in info["mobility_check"]
    )

    clm = load(BUNDLED_MODEL)
    q, _ = close_at_pose(clm, np.array([0, 0.02, 0.15, 0.3, 0.1, 0]), clm.q_home)
    assert locked_mobility(clm, q) == 0
    assert [lp["type"] for lp in info["loops"]] == ["spherical"] * 4


@pytest.mark.parametrize("name", ["3-prs", "6-ups", "2rus-2rrs", "3-rps"])
def test_other_mechanisms_by_name_in_both_engines(capsys, name):
    pose = {
        "3-prs": "z=0.45,rx=5deg,ry=3deg",
        "6-ups": "x=1cm,z=0.5,rz=4deg,ry=2deg",
        "2rus-2rrs": "y=1cm,z=0.3,rx=5deg",
        "3-rps": "z=0.35,rx=4deg,ry=-6deg",
    }[name]
    gen = run_json(capsys, "jacobian", "--model", name, "--pose", pose)
    ana = run_json(capsys, "jacobian", "--engine", "analytic", "--model", name, "--pose", pose)
    assert np.allclose(gen["GT"], ana["GT"], atol=1e-9) and np.isclose(
        gen["cond_Jdh"], ana["cond_Jdh"], rtol=1e-8
    )


def test_compare_command_measures_invariance(capsys):

    for extra in (
        ["--pose", "y=5mm,rx=10deg,ry=-15deg"],
        ["--rx", "-20deg:20deg:3", "--ry", "-20deg:20deg:3", "--y", "5mm"],
    ):
        out = run_json(capsys, "compare", "--model", "2pus-2prs", *extra)
        rows = {r["formulation"]: r for r in out["formulations"]}
        assert set(rows) == set(FORMULATIONS)
        for r in rows.values():
            assert r["unit_invariant_measured"] == r["unit_invariant_expected"], r["formulation"]
    assert main(["compare", "--model", "3-prs", "--engine", "analytic"]) == 0
    assert "char_length_opt" in capsys.readouterr().out


def test_model_command_for_every_mechanism_and_bad_geometry(tmp_path, capsys):

    for name in MECHANISMS:
        assert main(["model", name, "-o", str(tmp_path / f"{name}.urdf")]) == 0
    with pytest.raises(SystemExit):
        main(["model", "6-ups", "--l", "1", "-o", str(tmp_path / "x.urdf")])
    assert "--l does not apply to 6-ups" in capsys.readouterr().err


def test_compare_at_a_singular_pose_reports_inf(capsys):
    out = run_json(capsys, "compare", "--pose", "y=0,rx=0,ry=5deg")
    rows = {r["formulation"]: r for r in out["formulations"]}
    assert rows["extended"]["median_m"] is None or not np.isfinite(rows["extended"]["median_m"])
