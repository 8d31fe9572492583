"""``pm-dhj accuracy``: the JSON summary is the library's budget in the query's unit, the files
of ``--out`` hold the budget per pose, and errors are one line naming the flag."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import pm_dhj
from pm_dhj.differentiation import accuracy
from tests.helpers import run_cli

POSE = "y=30mm,z=150mm,rx=7deg,ry=-5deg"
TOL = "ra=0.05mm,l=0.1mm,slider_1.xyz[0]=0.05mm"


def _library(unit, **target):
    s = 1000.0 if unit == "mm" else 1.0
    model = pm_dhj.load("2pus-2prs", length_unit=unit)
    if not target:
        target = {"pose": dict(y=0.03 * s, z=0.15 * s, rx=np.radians(7), ry=np.radians(-5))}
    return accuracy(model, resolution="1um", tolerance=TOL, **target)


@pytest.mark.parametrize("unit", ["m", "mm"])
def test_json_is_the_librarys_budget_in_the_unit(unit):
    proc = run_cli("accuracy", "2pus-2prs", "--pose", POSE, "--resolution", "1um",
                   "--tolerance", TOL, "--units", unit, "--json")
    assert proc.returncode == 0, proc.stderr
    record = json.loads(proc.stdout)["worst_pose"]
    b = _library(unit)
    assert record["index"] == 0
    for k, name in enumerate(b.point_names):
        got = record["points"][name]
        assert np.isclose(got["worst"], b.point_worst_norm[0, k], rtol=1e-9)
        assert np.isclose(got["rms"], b.point_rms_norm[0, k], rtol=1e-9)
    assert record["dominant"]["source"] == b.dominant(0)["source"]
    s = 1000.0 if unit == "mm" else 1.0  # the same physical displacement in either unit
    m = _library("m")
    assert np.isclose(record["points"]["B1"]["worst"], s * m.point_worst_norm[0, 0], rtol=1e-7)
    assert np.isclose(record["pose_coordinates"]["rx"]["rms"], m.pose_rms[0, 3], rtol=1e-7)


def test_text_report_names_the_sources_and_the_dominant_one():
    proc = run_cli("accuracy", "--model", "2pus-2prs", "--pose", POSE, "--resolution", "1um",
                   "--tolerance", TOL, "--units", "mm")
    assert proc.returncode == 0, proc.stderr
    b = _library("mm")
    assert "slider_1 0.001 mm" in proc.stdout and "ra 0.05 mm" in proc.stdout
    assert f"dominant: {b.dominant(0)['source']} (" in proc.stdout


def test_out_writes_csv_summary_and_map(tmp_path):
    out = tmp_path / "acc"
    proc = run_cli("accuracy", "2pus-2prs", "--y", "20mm", "--z", "150mm", "--rx=5deg:15deg:3",
                   "--ry=-10deg:10deg:4", "--resolution", "1um", "--tolerance", TOL,
                   "--units", "mm", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == [
        "accuracy.csv", "accuracy_summary.json", "accuracy_worst.png"]
    rows = list(csv.DictReader((out / "accuracy.csv").open()))
    assert len(rows) == 12
    poses = np.array([[float(r[c]) for c in ("x", "y", "z", "rx", "ry", "rz")] for r in rows])
    b = _library("mm", grid=poses)
    np.testing.assert_allclose([float(r["B2_worst"]) for r in rows], b.point_worst_norm[:, 1],
                               rtol=1e-9)
    np.testing.assert_allclose([float(r["dz_rms"]) for r in rows], b.pose_rms[:, 2], rtol=1e-9)
    summary = json.loads((out / "accuracy_summary.json").read_text())
    i = summary["worst_pose"]["index"]
    assert i == b.worst_pose() and float(rows[i]["worst"]) == max(float(r["worst"]) for r in rows)
    assert summary["worst_pose"]["dominant"]["source"] == b.dominant(i)["source"]


@pytest.mark.parametrize("args, shown", [
    (["--pose", POSE], "give --resolution (actuators) or --tolerance"),
    (["--pose", POSE, "--resolution", "0.01deg"], "--resolution: no value for the prismatic"),
    (["--pose", POSE, "--resolution", "1um", "--tolerance", "zz=1mm"],
     "--tolerance: 'zz' is no design parameter"),
    (["--pose", POSE, "--rx", "1deg", "--resolution", "1um"], "give --pose or a grid (--rx)"),
    (["--pose", POSE, "--resolution", "1um", "--tolerance", "ra=0.05mm", "--engine",
      "analytic"], "design tolerances are differentiated on a loaded closed-loop model"),
])
def test_errors_are_one_line_naming_the_flag(args, shown):
    proc = run_cli("accuracy", "2pus-2prs", *args)
    assert proc.returncode == 2
    assert shown in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
