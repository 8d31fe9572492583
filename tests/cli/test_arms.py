"""The serial-arm commands: the contract of ``jacobian --model erd:ur5``, sweep, compare, robots."""

import json

import numpy as np
import pytest

from pm_dhj.cli import main
from pm_dhj.formats.robots import load_robot
from pm_dhj.viz.scenes import arm_scene
from pm_dhj.viz.viewer import RecordingWindow

CONTRACT = [
    "jacobian",
    "--model",
    "erd:ur5",
    "--frame",
    "tool0",
    "--point",
    "p1=0.1,0,0",
    "--point",
    "p2=0,0.1,0",
    "--point",
    "p3=0,0,0.1",
    "--q",
    "0.1,-1.2,1.0,-0.5,0.3,0.2",
    "--selection",
    "x@1; y@1; z@1; y@2; z@2; x@3",
]


def run_json(capsys, *args):
    assert main(list(args) + ["--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_contract_json_in_m_and_mm(capsys):
    m = run_json(capsys, *CONTRACT)
    mm = run_json(capsys, *CONTRACT, "--unit", "mm")
    for key in ("cond_Jdh", "Jdh", "unit", "q", "J", "cond_J", "cond_J_by_unit", "pose"):
        assert key in m, key
    assert m["unit"] == "m" and mm["unit"] == "mm"
    assert m["q"] == mm["q"] == [0.1, -1.2, 1.0, -0.5, 0.3, 0.2]
    assert np.isclose(m["cond_Jdh"], mm["cond_Jdh"], rtol=1e-10)
    assert np.allclose(np.array(mm["Jdh"]), 1000 * np.array(m["Jdh"]), atol=1e-9)
    assert m["points_in_frame"] == [[0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
    assert mm["cond_J_by_unit"]["mm"] / mm["cond_J_by_unit"]["m"] > 100


def test_points_take_units_and_give_the_same_result(capsys):
    si = run_json(capsys, *CONTRACT)
    args = [a.replace("0.1", "100mm") if a.startswith("p") else a for a in CONTRACT]
    with_units = run_json(capsys, *args)
    assert np.isclose(si["cond_Jdh"], with_units["cond_Jdh"], rtol=1e-12)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--model", "erd:nope"], "no robot of that name"),
        (["--model", "erd:ur5", "--frame", "nope"], "'nope'"),
        (["--model", "erd:ur5", "--q", "1,2"], "2 values given"),
        (["--model", "erd:ur5", "--point", "p1=1,2"], "NAME=X,Y,Z"),
        (["--model", "erd:ur5", "--pose", "z=1"], "serial arm"),
        (["--q", "1,2,3,4"], "actuated joints [1.0, 2.0, 3.0, 4.0]"),  # a PM's actuators
        (["--q", "1,2"], "2 values given; "),
        (["--q", "0,0,0,0", "--frame", "tool"], "applies to a serial arm"),
        (["--q", "0,0,0,0", "--pose", "z=0.15"], "not both"),
        (["--model", "erd:ur5", "--engine", "analytic"], "no closed form"),
    ],
)
def test_bad_arm_input_is_one_line(capsys, extra, message):
    with pytest.raises(SystemExit) as exit_info:
        main(["jacobian", *extra])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_joint_sweep_files_and_unit_invariance(tmp_path, capsys):
    out = tmp_path / "ur5"
    code = main(
        [
            "sweep",
            "--model",
            "erd:ur5",
            "--q",
            "0.1,-1.2,1.0,-0.5,0.3,0.2",
            "--joint",
            "shoulder_lift_joint=-2.5:-0.5:9",
            "--joint",
            "3=-2.5:2.5:11",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert {"sweep.csv", "cond_maps.png", "summary.json", "report.md"} <= {
        p.name for p in out.iterdir()
    }
    ui = summary["unit_invariance"]
    assert ui["cond_Jdh_max_rel_diff_mm_vs_m"] < 1e-8 and ui["same_status_m_and_mm"]
    assert ui["cond_J_ratio_mm_over_m"]["max"] > 10
    assert summary["per_unit"]["m"]["n_configurations"] == 99
    rows = (out / "sweep.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 99 and rows[0].startswith("unit,shoulder_pan_joint")


def test_compare_and_robots(capsys):
    table = run_json(capsys, "compare", "--model", "erd:panda")
    rows = {r["formulation"]: r for r in table["formulations"]}
    assert rows["conventional"]["unit_invariant_measured"] is False
    assert rows["extended"]["unit_invariant_measured"] is True
    assert np.isfinite(rows["point_full"]["median_m"])
    robots = run_json(capsys, "robots")
    names = {r["model"]: r for r in robots}
    assert names["erd:ur5"]["joints"] == 6 and names["erd:panda"]["joints"] == 7
    assert names["erd:ur5"]["note"] == "ok"


def test_show_draws_the_arm_with_its_points(tmp_path, capsys):
    page = tmp_path / "panda.html"
    assert main(["show", "--model", "erd:panda", "--html", str(page)]) == 0
    assert "cond(J_dh)" in page.read_text() and "cond(J_dh)" in capsys.readouterr().out
    arm = load_robot("erd:panda")
    builder, _, cond, status = arm_scene(arm, arm.q_reference)
    window = RecordingWindow()
    builder(window)
    paths = {path for _, path, _ in window.commands}
    assert {f"/meshcat/pm_dhj/points/p{k}" for k in (1, 2, 3)} <= paths
    meshes = [p for p in paths if p.startswith("/meshcat/pm/visuals/panda_link")]
    assert len(meshes) >= 8 and status == "ok" and np.isfinite(cond)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--joint", "nope=0:1:3"], "no such joint"),
        (["--joint", "elbow_joint=0:1"], "neither a value nor"),
        ([], "--joint: give at least one joint"),
        (["--joint", "3=0:1:3", "--selection", "all"], "parallel manipulators"),
    ],
)
def test_bad_joint_sweeps_are_one_line(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit):
        main(["sweep", "--model", "erd:ur5", "--out", str(tmp_path / "o"), *args])
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_info_and_selections_take_arms(capsys):
    info = run_json(capsys, "info", "erd:panda")
    assert info["frame"] == "panda_hand_tcp" and len(info["joints"]) == 7
    found = run_json(capsys, "selections", "--model", "erd:ur5", "--q", "0.1,-1.2,1.0,-0.5,0.3,0.2")
    conds = [s["cond_Jdh"] for s in found["selections"]]
    assert conds == sorted(conds) and len(found["rows"]) == 18
    best = found["selections"][0]["selection"]
    q = ["--q", "0.1,-1.2,1.0,-0.5,0.3,0.2"]
    at_best = run_json(capsys, "jacobian", "--model", "erd:ur5", *q, "--selection", best)
    assert np.isclose(at_best["cond_Jdh"], conds[0], rtol=1e-10)
