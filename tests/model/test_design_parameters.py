"""Design parameters by name (issue 31): every bundled mechanism declares its own, and each one
set with ``pm-dhj model NAME --set`` gives a URDF whose J_dh is the closed form's built with it."""

import json
from dataclasses import fields

import numpy as np
import pytest

import pm_dhj
from pm_dhj.cli import main
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.model.registry import MECHANISMS, BundledMechanism, Mechanism, mechanism

CASES = [(name, p.name) for name, entry in MECHANISMS.items() for p in entry.parameters]


def _changed(p):
    """A value of parameter ``p`` other than its default, as a --set text and in SI."""
    if p.unit == "angle":
        value = p.default + np.radians(4.0)
        return f"{float(np.degrees(value))!r}deg", value
    value = p.default * 1.08
    return f"{value * 1000!r}mm", value


SAME_JACOBIAN = {("delta", "w")}
"""The parallelogram's width moves the bars, not the platform: J_dh does not depend on it."""


def _pose(model):
    """A regular pose near the home: each independent coordinate a little off it."""
    pose = np.array(model.home_pose, float)
    offsets = {0: 0.011, 1: -0.007, 2: 0.009, 3: 0.05, 4: -0.04, 5: 0.03}
    for k in model.motion.independent:
        pose[k] += offsets[k] * (model.size if k < 3 else 1.0)
    return pose[None]


def test_every_field_of_each_closed_form_is_a_declared_parameter():
    """The declared names are the closed form's design fields (every float field: lengths,
    home height, angles), units from the closed form and defaults its own defaults."""
    for name, entry in MECHANISMS.items():
        cls = entry.closed_form
        floats = [f for f in fields(cls) if f.type in (float, "float")]
        assert {f.name for f in floats} == set(entry.parameter_names), name
        for f in floats:
            p = entry.parameter(f.name)
            assert p.unit == ("angle" if f.name in cls._not_lengths else "length")
            assert p.default == pytest.approx(float(f.default), rel=1e-15)
            assert p.meaning and p.meaning[0].islower()


@pytest.mark.parametrize(("name", "param"), CASES, ids=[f"{n}-{p}" for n, p in CASES])
def test_a_parameter_set_on_the_command_line_round_trips(tmp_path, capsys, name, param):
    entry = mechanism(name)
    text, value = _changed(entry.parameter(param))
    out = tmp_path / f"{name}.urdf"
    assert main(["model", name, "--set", f"{param}={text}", "-o", str(out)]) == 0
    assert f"{param}=" in capsys.readouterr().out
    closed = entry.closed_form(**{param: value})
    assert getattr(closed, param) != getattr(entry.closed_form(), param)
    generic = pm_dhj.load(out)
    pose = _pose(closed)
    a = pm_dhj.evaluate(closed, pose)
    g = pm_dhj.evaluate(generic, pose)
    assert a.status[0] == g.status[0] == "ok", (a.problems, g.problems)
    assert np.isfinite(a.cond_Jdh[0])
    assert g.cond_Jdh[0] == pytest.approx(a.cond_Jdh[0], rel=1e-9)
    assert out.read_text() != entry.urdf.read_text()
    if param == "home_z":  # the same machine, assembled at another home
        assert generic.home_pose[2] == pytest.approx(value, rel=1e-12)
        assert generic.home_pose[2] != pm_dhj.load(name).home_pose[2]
        return
    if (name, param) in SAME_JACOBIAN:
        return
    # the default design is another machine: the parameter did reach the file
    default = pm_dhj.evaluate(pm_dhj.load(name), pose)
    assert default.status[0] != "ok" or not np.isclose(
        default.cond_Jdh[0], a.cond_Jdh[0], rtol=1e-6
    )


def test_an_unknown_parameter_is_one_line_naming_it_and_the_known_ones(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["model", "delta", "--set", "l=0.5", "-o", str(tmp_path / "x.urdf")])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--set l" in err[0]
    assert "ra, rb, l1, l2, w, home_z" in err[0]
    assert not (tmp_path / "x.urdf").exists()
    with pytest.raises(InputError) as info:
        mechanism("3-rrr").design_values({"h": 0.1})
    assert info.value.param == "design" and "'h'" not in str(info.value)
    assert "h: no design parameter of 3-rrr (its parameters: ra, rb, l1, l2)" in str(info.value)


@pytest.mark.parametrize(
    ("given", "needle"),
    [
        (["--set", "l2"], "write NAME=VALUE"),
        (["--set", "l2=abc"], "--set l2: cannot read 'abc'"),
        (["--set", "l2=-3mm"], "--set l2: must be a positive length"),
        (["--set", "l2=1deg"], "not a length unit"),
        (["--set", "l2=0.5", "--set", "l2=0.6"], "--set l2: given twice"),
        (["--ra", "0.1", "--set", "ra=0.1"], "--ra and --set ra"),
        (["--l", "0.5"], "--l does not apply to delta"),
    ],
)
def test_bad_design_values_are_one_line(tmp_path, capsys, given, needle):
    with pytest.raises(SystemExit):
        main(["model", "delta", *given, "-o", str(tmp_path / "x.urdf")])
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_model_help_lists_exactly_that_mechanisms_parameters(capsys):
    for name, entry in MECHANISMS.items():
        with pytest.raises(SystemExit):
            main(["model", name, "--help"])
        text = capsys.readouterr().out
        table = text.split(f"design parameters of {name}", 1)[1]
        listed = [line.split()[0] for line in table.splitlines()[1:] if line.strip()]
        assert listed == list(entry.parameter_names), name
        for old in ("l", "h"):
            assert (f"--{old} " in text) == (old in entry.parameter_names), (name, old)


def test_the_old_flags_are_aliases_of_set(tmp_path):
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    assert main(["model", "2pus-2prs", "--ra", "250mm", "--l", "0.7", "-o", str(a)]) == 0
    assert main(["model", "2pus-2prs", "--set", "ra=250mm", "--set", "l=0.7", "-o", str(b)]) == 0
    assert a.read_text() == b.read_text()
    assert a.read_text() != MECHANISMS["2pus-2prs"].urdf.read_text()


def test_info_lists_the_parameters(capsys):
    for name in ("delta", "6-ups"):
        entry = MECHANISMS[name]
        assert main(["info", name, "--json"]) in (0, None)
        record = json.loads(capsys.readouterr().out)
        assert [p["name"] for p in record["parameters"]] == list(entry.parameter_names)
        for p in record["parameters"]:
            assert p["default"] == getattr(entry.closed_form, p["name"])
            assert p["unit"] in ("length", "angle") and p["meaning"]
        assert main(["info", name]) in (0, None)
        text = capsys.readouterr().out
        for p in entry.parameters:
            assert any(line.split()[:2] == [p.name, p.unit] for line in text.splitlines())
    assert main(["info", str(MECHANISMS["delta"].urdf), "--json"]) in (0, None)
    assert "parameters" not in json.loads(capsys.readouterr().out)  # a file: no registry entry


def test_the_old_class_name_and_imports_keep_working():
    assert Mechanism is BundledMechanism
    from pm_dhj.model import Mechanism as Old

    assert Old is BundledMechanism


def test_six_ups_angles_reach_the_file(tmp_path):
    """beta_b set in degrees moves the base joints: the URDF's base points follow it."""
    out = tmp_path / "ups.urdf"
    assert main(["model", "6-ups", "--set", "beta_b=20deg", "-o", str(out)]) == 0
    closed = pm_dhj.engines.analytic.GoughStewart6UPS(beta_b=np.radians(20.0))
    generic = pm_dhj.load(out)
    pose = np.array([[0.01, -0.02, 0.5, 0.03, -0.02, 0.04]])
    a, g = pm_dhj.evaluate(closed, pose), pm_dhj.evaluate(generic, pose)
    assert g.cond_Jdh[0] == pytest.approx(a.cond_Jdh[0], rel=1e-9)
    assert POSE_COORDS  # the pose above drives all six
