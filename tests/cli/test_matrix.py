"""Every subcommand on every bundled mechanism, with the options that have made tracebacks:
``--meshcat``, ``--html``, ``--jobs 2``, ``--selection all``, on a small grid about each
mechanism's home pose (a few poses: the matrix runs in well under a minute).

Each run must exit 0, write the files it names, and print no traceback; ``sweep --meshcat
--html`` once failed with ``AttributeError: this grid does not drive rx`` on every mechanism
whose grid does not drive both rx and ry (3-RRR, 4-RRR, Delta, 3-UPU).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.model.registry import MECHANISMS, load, mechanism
from pm_dhj.study.sweep import model_grid
from tests.helpers import run_cli


def _quantity(coord, value):
    return f"{np.degrees(value):.9g}deg" if coord.startswith("r") else f"{value * 1000:.9g}mm"


def _small_grid(clm):
    """``--COORD RANGE`` of the mechanism's own grid axes: its two map axes over 2 values each
    at +-5 % of the model size (+-5 deg) about home, the other two at home: 4 poses."""
    grid = model_grid(clm)
    home = clm.home_pose / (1000.0 if clm.length_unit == "mm" else 1.0)
    args = []
    for k, coord in enumerate(grid.coords):
        centre = float(home[POSE_COORDS.index(coord)])
        if k < 2:
            args += [f"--{coord}", _quantity(coord, centre)]
        else:
            span = np.radians(5.0) if coord.startswith("r") else 0.05 * clm.size
            args += [
                f"--{coord}",
                f"{_quantity(coord, centre - span)}:{_quantity(coord, centre + span)}:2",
            ]
    return args


def _home_pose(clm):
    """``--pose`` of the home pose, its independent coordinates with units."""
    home = clm.home_pose / (1000.0 if clm.length_unit == "mm" else 1.0)
    return ",".join(
        f"{POSE_COORDS[k]}={_quantity(POSE_COORDS[k], home[k])}" for k in clm.motion.independent
    )


def _ok(result, *files):
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr + result.stdout, result.stderr
    for path in files:
        assert path.is_file() and path.stat().st_size > 0, path


@pytest.mark.parametrize("name", MECHANISMS)
def test_every_subcommand_runs_on_every_bundled_mechanism(name, tmp_path):
    clm = load(name)
    pose = _home_pose(clm)

    urdf = tmp_path / f"{name}.urdf"
    _ok(run_cli("model", name, "-o", urdf), urdf)
    _ok(run_cli("info", urdf))
    _ok(run_cli("info", urdf, "--json"))

    jac = run_cli("jacobian", "--model", name, "--pose", pose, "--json")
    _ok(jac)
    answer = json.loads(jac.stdout)
    if answer["status"] == "ok":  # the 2PUS-2PRS's home is a singular pose: J_dh is null there
        assert np.all(np.isfinite(np.asarray(answer["Jdh"], float)))
    _ok(run_cli("selections", "--model", name, "--pose", pose))
    _ok(run_cli("compare", "--model", name, "--pose", pose))

    page = tmp_path / "show.html"
    _ok(run_cli("show", "--model", name, "--pose", pose, "--html", page), page)

    out, sweep_page = tmp_path / "sweep", tmp_path / "sweep.html"
    swept = run_cli(
        "sweep", "--model", name, *_small_grid(clm), "--out", out, "--no-progress",
        "--units", "m", "--meshcat", "--html", sweep_page, "--jobs", "2", "--selection", "all",
    )  # fmt: skip
    _ok(swept, sweep_page, *(out / f for f in ("sweep.csv", "summary.json", "report.md")))
    _ok(swept, out / "selections.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["per_unit"]["m"]["n_poses"] == 4
    assert summary["per_unit"]["m"]["n_ok"] > 0, "the small grid about home reaches no pose"

    ra = float(mechanism(name).closed_form.ra)
    designs = tmp_path / "designs"
    study = [
        "optimize", "--model", name, "--out", designs, "--no-progress", "--units", "m",
        "--rx", "0", "--ry", "0", "grid", "--ra", f"{0.9 * ra}:{ra}:2",
    ]  # fmt: skip
    _ok(run_cli(*study), designs / "designs.csv")


def test_the_animation_runs_through_a_layer_that_reaches_poses():
    """The paper's grid on the 2RUS-2RRS (home z = 300 mm) reaches nothing at its middle layer
    (z = 150 mm): ``sweep --meshcat`` then failed with "no pose of the animated slice is
    reachable" though other layers have regular poses. The animation takes the layer with the
    most regular poses, and the middle one where it is as good as any."""
    from types import SimpleNamespace

    from pm_dhj.study.grid import Grid
    from pm_dhj.viz.scenes import sweep_frames

    grid = Grid(
        x=[0.0], z=[0.1, 0.15, 0.2], rx=np.radians([-5, 0, 5]), ry=np.radians([-5, 5]),
        coords=("x", "z", "rx", "ry"),
    )  # fmt: skip
    status = np.full(grid.shape, "unreachable", dtype=object)
    status[0, 2, 1:, :] = "ok"  # only the top layer reaches poses
    result = SimpleNamespace(grid=grid, units=("m",), data={"m": {"status": status}})
    indices, poses = sweep_frames(result, 300)
    assert {i[1] for i in indices} == {2}
    np.testing.assert_allclose(poses[:, 2], 0.2, rtol=1e-15)
    assert len(indices) == 6
    status[0, 1, 0, 0] = "ok"
    status[0, 2] = "unreachable"
    indices, _ = sweep_frames(result, 300)
    assert {i[1] for i in indices} == {1}
