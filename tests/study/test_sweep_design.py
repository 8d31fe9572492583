"""``sweep(model, grid, design={...})``: a bundled mechanism's design parameters by name, for
the closed form and the generated URDF alike; the old ``ra=`` keywords say the same."""

import ast
import inspect
import json
from pathlib import Path

import numpy as np
import pytest

import pm_dhj
from pm_dhj.cli import main
from pm_dhj.core.errors import InputError
from pm_dhj.study.grid import Grid
from pm_dhj.study.sweep import sweep

GRID = Grid([0.0], [0.0], [0.33, 0.37], [0.0, 0.01], coords=("rz", "y", "z", "x"))
ROOT = Path(__file__).resolve().parents[2]


def _cond(result):
    return result.data["m"]["cond_Jdh"]


def test_a_design_by_name_gives_the_same_numbers_with_both_engines():
    kw = dict(units=("m",), progress=False, design={"l2": 0.48})
    analytic = sweep("delta", GRID, engine="analytic", **kw)
    generic = sweep("delta", GRID, engine="generic", **kw)
    default = sweep("delta", GRID, units=("m",), engine="analytic", progress=False)
    assert (analytic.data["m"]["status"] == "ok").all()
    np.testing.assert_allclose(_cond(generic), _cond(analytic), rtol=1e-9)
    assert not np.allclose(_cond(default), _cond(analytic), rtol=1e-3)
    # the independent reference: the closed form built with that rod length
    closed = pm_dhj.engines.analytic.Delta(l2=0.48)
    direct = pm_dhj.evaluate(closed, GRID.poses().reshape(-1, 6)).cond_Jdh
    np.testing.assert_allclose(_cond(analytic).ravel(), direct, rtol=1e-12)
    assert analytic.model == generic.model == "delta with l2=0.48"


def test_the_old_keywords_map_into_design():
    grid = Grid(z=[0.15], rx=[0.0, 0.1], ry=[0.05])
    kw = dict(units=("m",), engine="analytic", progress=False)
    old = sweep(None, grid, ra=0.25, **kw)
    new = sweep(None, grid, design={"ra": 0.25}, **kw)
    text = sweep(None, grid, design={"ra": "250mm"}, **kw)
    np.testing.assert_array_equal(_cond(old), _cond(new))
    np.testing.assert_allclose(_cond(text), _cond(new), rtol=1e-12)
    assert not np.allclose(_cond(new), _cond(sweep(None, grid, **kw)))


@pytest.mark.parametrize(
    ("kw", "error", "needle"),
    [
        ({"design": {"l": 0.5}}, InputError, "l: no design parameter of delta"),
        ({"design": {"l2": -0.5}}, InputError, "design=l2: must be a positive length"),
        ({"design": [("l2", 0.5)]}, InputError, "give a mapping"),
        ({"ra": 0.1, "design": {"ra": 0.1}}, InputError, "give it once"),
        ({"l2": 0.5}, TypeError, "unexpected keyword argument 'l2'"),
    ],
)
def test_bad_designs_are_refused_before_the_sweep(kw, error, needle):
    with pytest.raises(error, match=needle):
        sweep("delta", GRID, units=("m",), engine="analytic", progress=False, **kw)


def test_a_design_needs_a_bundled_name():
    with pytest.raises(InputError, match="bundled mechanism") as info:
        sweep(str(ROOT / "models" / "urdf" / "pm_delta.urdf"), GRID, design={"l2": 0.5})
    assert "design" in info.value.param
    with pytest.raises(InputError, match="engine already built"):
        sweep(pm_dhj.load("delta"), GRID, design={"l2": 0.5}, progress=False)


def test_no_mechanisms_names_in_the_generic_signatures():
    """No function of pm_dhj/study or pm_dhj/dhj takes the 2PUS-2PRS's ra, rb, l, h."""
    assert not {"ra", "rb", "l", "h"} & set(inspect.signature(sweep).parameters)
    for folder in ("study", "dhj"):
        for path in (ROOT / "pm_dhj" / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    args = node.args.args + node.args.kwonlyargs + node.args.posonlyargs
                    named = {a.arg for a in args} & {"ra", "rb", "l", "h"}
                    assert not named, (path.name, node.name, named)


def test_sweep_and_compare_take_set(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--model", "delta", "--engine", "analytic", "--set", "l2=480mm"]
    grid = ["--x", "0:0.01:2", "--y", "0", "--z", "0.33:0.37:2", "--units", "m"]
    assert main([*argv, *grid, "--out", str(out), "--no-progress"]) == 0
    summary = (out / "summary.json").read_text()
    assert "delta with l2=480mm" in summary
    with pytest.raises(SystemExit):
        main(["sweep", "--model", "delta", "--set", "l=1", *grid, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--set l: no design parameter of delta" in err[-1]
    medians = []
    for extra in (["--set", "l2=480mm"], []):
        pose = ["--pose", "x=0.01,z=0.35", "--json"]
        assert main(["compare", "--model", "delta", "--engine", "analytic", *pose, *extra]) in (
            0,
            None,
        )
        rows = json.loads(capsys.readouterr().out)["formulations"]
        medians.append(next(r["median_m"] for r in rows if r["formulation"] == "extended"))
    closed = pm_dhj.engines.analytic.Delta(l2=0.48)
    expected = pm_dhj.evaluate(closed, np.array([[0.01, 0, 0.35, 0, 0, 0]])).cond_Jdh[0]
    assert medians[0] == pytest.approx(expected, rel=1e-9) and medians[1] != medians[0]


def test_the_generated_urdf_lives_in_a_private_folder_removed_at_exit():
    import subprocess
    import sys

    code = (
        "import pm_dhj; e = pm_dhj.make_engine('generic', 'mm', 'delta', design={'w': 0.05});"
        "print(e.source)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    path = Path(proc.stdout.strip())
    assert path.name.endswith(".urdf") and path.parent.name.startswith("pm_dhj-design-")
    assert not path.parent.exists()
