"""Hostile input at every boundary: a typed error that names the culprit, never a hang, a
traceback from inside NumPy/LAPACK, or a silent wrong answer."""

import re

import numpy as np
import pytest

import pm_dhj
from pm_dhj import InputError, ModelError, SelectionError
from pm_dhj.core.units import parse_range
from pm_dhj.core.validate import check_pose_magnitudes, check_poses, positive_length, real_array
from pm_dhj.engines import GoughStewart6UPS, Pm2PUS2PRS
from pm_dhj.kinematics.closure import gauss_newton
from pm_dhj.model import BUNDLED_MODEL
from pm_dhj.study import design_study
from tests.helpers import run_cli, swap

TEXT = BUNDLED_MODEL.read_text()
HOME_SLIDER = r'<pm:joint name="slider_1" value="[^"]*"/>'


def write(tmp_path, text, name="m.urdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_validators_name_what_is_wrong():
    assert real_array([1, 2], "x").dtype == float
    with pytest.raises(InputError, match="ra: .* not real"):
        real_array(1 + 2j, "ra")
    with pytest.raises(InputError, match="ra: .* not finite"):
        real_array(float("nan"), "ra")
    with pytest.raises(InputError, match="l: must be a positive length"):
        positive_length(-0.3, "l")
    with pytest.raises(InputError, match="poses: none given"):
        check_poses(np.zeros((0, 6)))
    with pytest.raises(InputError, match="pose 1: z = 1e\\+200 is beyond 1000 model sizes"):
        check_pose_magnitudes(np.array([[0, 0, 0.1, 0, 0, 0], [0, 0, 1e200, 0, 0, 0]]), 0.687, "m")
    with pytest.raises(InputError, match="pose 0: rx = 1e\\+09 is beyond 100 rad"):
        check_pose_magnitudes(np.array([[0, 0, 0.1, 1e9, 0, 0]]), 0.687, "m")


def test_a_home_joint_value_of_1e308_is_refused_at_once(tmp_path):
    path = write(tmp_path, swap(TEXT, HOME_SLIDER, '<pm:joint name="slider_1" value="1e308"/>'))
    proc = run_cli("info", path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert re.search(r"m.urdf:\d+: <joint>: value='1e308' is beyond", proc.stderr), proc.stderr


def test_huge_numbers_in_a_model_name_the_element(tmp_path):
    points = swap(
        TEXT, 'name="B1" link="platform" xyz="[^"]*"', 'name="B1" link="platform" xyz="1e299 0 0"'
    )
    with pytest.raises(ModelError, match=r"<point>: xyz='1e299 0 0' is beyond"):
        pm_dhj.load(write(tmp_path, points))
    origin = swap(
        TEXT,
        r'<child link="carriage_1"/>\n    <origin xyz="[^"]*"',
        '<child link="carriage_1"/>\n    <origin xyz="1e299 0 0"',
    )
    with pytest.raises(ModelError, match="origin of joint 'slider_1' is not finite or beyond"):
        pm_dhj.load(write(tmp_path, origin, "o.urdf"))


def test_the_closure_stops_on_non_finite_input_before_lapack():
    calls = []

    def evaluate(q):
        calls.append(q)
        return np.array([np.nan, 1.0]), np.ones((2, 2))

    q, r, converged = gauss_newton(
        evaluate, np.zeros(2), lambda q, dq: q + dq, np.ones(2), np.ones(2)
    )
    assert not converged and len(calls) == 1


def test_a_far_start_fails_the_closure_with_a_typed_error():
    clm = pm_dhj.load(BUNDLED_MODEL)
    q0 = clm.q_home.copy()
    q0[clm.actuated_idx_q[0]] = 1e300
    with pytest.raises(pm_dhj.ClosureError, match="does not close"):
        pm_dhj.kinematics.close_at_pose(clm, clm.home_pose, q0)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["jacobian", "--pose", "z=1e200"], "pose 0: z = 1e+200 is beyond"),
        (
            ["jacobian", "--pose", "z=150mm", "--selection", "1e300*y@(1,3); z@1; z@2; z@3"],
            "row 1: factor 1e300",
        ),
        (
            ["jacobian", "--pose", "z=150mm", "--selection", "0*y@(1,3); z@1; z@2; z@3"],
            "row 1: factor 0",
        ),
        (
            ["sweep", "--rx", "0:1:10000000000", "--out", "never"],
            "--rx: count 10,000,000,000 is more than",
        ),
        (["sweep", "--z", "1e200", "--out", "never"], "z = 1e+200 is beyond"),
        (
            ["sweep", "--selection", "z@1; z@2", "--out", "never"],
            "selection has 2 rows but the motion TyTzRxRy",
        ),
        (["sweep", "--jobs", "100000", "--out", "never"], "jobs: 100000; give a whole number"),
        (
            [
                "optimize",
                "--ra",
                "100mm:300mm:1000",
                "--rb",
                "350mm:550mm:1000",
                "--l",
                "500mm:900mm:1000",
            ],
            "designs: 1,000,000,000 is more than the limit",
        ),
    ],
)
def test_cli_refuses_hostile_values_in_one_line(args, needle, tmp_path):
    proc = run_cli(*args, cwd=tmp_path)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and needle in lines[0], proc.stderr
    assert not (tmp_path / "never").exists()


@pytest.mark.parametrize("bad", [1 + 1j, float("nan"), -0.2, "0.2", True, 0.0])
def test_closed_form_geometry_is_checked_by_field(bad):
    with pytest.raises(InputError, match="Pm2PUS2PRS.ra"):
        Pm2PUS2PRS(ra=bad)


def test_closed_form_angles_are_checked():
    with pytest.raises(InputError, match="GoughStewart6UPS.beta_b"):
        GoughStewart6UPS(beta_b=float("inf"))


def test_api_inputs_that_used_to_be_accepted():
    model = Pm2PUS2PRS()
    small = {"z": [0.15], "rx": [0.1, 0.2], "ry": [0.0]}
    mm = pm_dhj.sweep(model, small, units="mm", progress=False)
    assert mm.units == ("mm",) and mm.data["mm"]["pose"][0, 0, 0, 0, 2] == pytest.approx(150.0)
    with pytest.raises(SelectionError, match="2 rows"):
        pm_dhj.sweep(model, small, selection="z@1; z@2", progress=False)
    with pytest.raises(InputError, match="grid poses: 10,000,000,000"):
        pm_dhj.sweep(
            model,
            pm_dhj.Grid(y=np.zeros(100), z=np.zeros(100), rx=np.zeros(1000), ry=np.zeros(1000)),
            progress=False,
        )
    with pytest.raises(InputError, match="poses: none given"):
        pm_dhj.evaluate(model, np.zeros((0, 6)))
    with pytest.raises(SelectionError, match="not a text spec"):
        pm_dhj.compile_selection(3, np.zeros((1, 4, 3)), model.motion)
    with pytest.raises(InputError, match="units"):
        pm_dhj.sweep(model, small, units="km", progress=False)
    with pytest.raises(InputError, match="jobs"):
        pm_dhj.sweep(model, small, jobs=0, progress=False)
    with pytest.raises(InputError, match="designs"):
        design_study(
            "2pus-2prs", {"ra": np.linspace(0.1, 0.3, 1000), "rb": np.linspace(0.35, 0.5, 1000)}
        )
    with pytest.raises(InputError, match="count"):
        parse_range("0:1:0", "length")
