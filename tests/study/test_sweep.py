import csv
import importlib
import json
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest

import pm_dhj
import pm_dhj.reports.sweep_report
from pm_dhj.cli import main
from pm_dhj.io.tables import csv_columns
from pm_dhj.reports.sweep_report import write_outputs
from tests.helpers import ROOT, run_cli

sweep_module = importlib.import_module("pm_dhj.study.sweep")


def small_grid():
    return pm_dhj.Grid(
        y=np.array([0.0, 0.01]),
        z=np.array([0.1, 0.2]),
        rx=np.radians([-30.0, 0.0, 25.0]),
        ry=np.radians([-40.0, 0.0, 10.0, 45.0]),
    )


@pytest.fixture(scope="module")
def generic_result():
    return pm_dhj.sweep(grid=small_grid(), progress=False)


@pytest.fixture(scope="module")
def outputs(tmp_path_factory, generic_result):
    out = tmp_path_factory.mktemp("sweep")
    return out, write_outputs(generic_result, out)


def test_sweep_equals_per_pose_jacobian_command(generic_result, capsys):
    g = generic_result.grid
    for idx in [(0, 0, 0, 0), (1, 1, 2, 3), (0, 1, 2, 1), (1, 0, 0, 2)]:
        iy, iz, irx, iry = idx
        pose = f"y={g.y[iy]}m,z={g.z[iz]}m,rx={g.rx[irx]},ry={g.ry[iry]}"
        for unit in ("m", "mm"):
            assert main(["jacobian", "--pose", pose, "--unit", unit, "--json"]) == 0
            ref = json.loads(capsys.readouterr().out)
            d = generic_result.data[unit]
            assert d["cond_Jdh"][idx] == pytest.approx(ref["cond_Jdh"], rel=1e-10)
            assert d["cond_G"][idx] == pytest.approx(ref["cond_G"], rel=1e-10)
            assert np.allclose(d["q"][idx], ref["q"], rtol=1e-10)
            assert np.allclose(d["sv_Jdh"][idx], ref["singular_values_Jdh"], rtol=1e-10)


def test_singular_line_and_unit_invariance(generic_result):
    m, mm = generic_result.data["m"], generic_result.data["mm"]
    assert np.all(m["status"][0, :, 1, :] == "singular")  # y = 0, rx = 0
    assert np.all(m["status"][1] == "ok")  # y = 10 mm: no singular pose on this grid
    ok = m["status"] == "ok"
    assert np.allclose(mm["cond_Jdh"][ok], m["cond_Jdh"][ok], rtol=1e-9, atol=0)
    assert np.all(mm["cond_G"][ok] / m["cond_G"][ok] > 10)


def test_analytic_and_generic_sweeps_agree(generic_result):
    ana = pm_dhj.sweep(grid=small_grid(), engine="analytic", progress=False)
    for unit in ("m", "mm"):
        assert np.array_equal(ana.data[unit]["status"], generic_result.data[unit]["status"])
        ok = ana.valid(unit)
        assert np.allclose(
            ana.data[unit]["cond_Jdh"][ok], generic_result.data[unit]["cond_Jdh"][ok], rtol=1e-8
        )


def test_csv_schema(outputs, generic_result):
    out, _ = outputs
    with open(out / "sweep.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == csv_columns(4)
    assert len(rows) - 1 == generic_result.grid.size * 2
    body = [dict(zip(rows[0], r)) for r in rows[1:]]
    assert {r["unit"] for r in body} == {"m", "mm"}
    assert {r["status"] for r in body} == {"ok", "singular"}
    first_mm = next(r for r in body if r["unit"] == "mm")
    assert float(first_mm["z"]) == pytest.approx(100.0)
    for r in body:
        if r["status"] == "ok":
            assert float(r["cond_Jdh"]) >= 1 and 0 < float(r["lci"]) <= 1
            assert float(r["lci"]) == pytest.approx(1 / float(r["cond_Jdh"]))


def test_pngs_exist_with_size_and_content(outputs):
    out, summary = outputs
    for name, shape in (
        ("cond_G_m.png", (520, 640)),
        ("cond_G_mm.png", (520, 640)),
        ("cond_Jdh.png", (520, 1120)),
    ):
        img = mpimg.imread(out / name)
        assert img.shape[:2] == shape, name
        assert img[..., :3].std() > 0.05, f"{name} looks blank"
        assert name in summary["files"]
    # the rx = 0 line is singular, of class direct: drawn in that class's colour (#9467bd)
    img = mpimg.imread(out / "cond_Jdh.png")[..., :3]
    purple = np.all(np.abs(img - np.array([0x94, 0x67, 0xBD]) / 255) < 0.02, axis=-1)
    assert purple.sum() > 100
    assert summary["per_unit"]["m"]["share_singularity"]["direct"] > 0
    lti = mpimg.imread(out / "lti.png")[..., :3]
    assert lti.shape[:2] == (520, 1120) and lti.std() > 0.05 and "lti.png" in summary["files"]


def test_summary_and_report(outputs):
    out, summary = outputs
    saved = json.loads((out / "summary.json").read_text())
    assert saved["unit_invariance"]["cond_Jdh_max_rel_diff_mm_vs_m"] < 1e-9
    assert saved["unit_invariance"]["cond_G_ratio_mm_over_m"]["min"] > 10
    assert saved["per_unit"]["m"]["share_singular"] == pytest.approx(8 / 48)
    assert 0 < saved["per_unit"]["m"]["gci"] < 1
    report = (out / "report.md").read_text()
    assert "![cond_Jdh.png](cond_Jdh.png)" in report and "Unit invariance" in report


def test_selection_study_refutes_same_result_claim():
    grid = pm_dhj.Grid(
        z=np.array([0.15]), rx=np.radians([-30.0, 20.0]), ry=np.radians([-20.0, 30.0])
    )
    result = pm_dhj.sweep(grid=grid, engine="analytic", progress=False, study_selections=True)
    summary = pm_dhj.reports.sweep_report.summarize(result)["selection_study"]
    assert summary["n_valid_selections"] > 100
    assert summary["same_result_claim_holds"] is False
    assert summary["each_unit_invariant_max_rel_diff"] < 1e-8


def test_interrupt_keeps_finished_rows(monkeypatch, tmp_path):
    calls = {"n": 0}
    original = sweep_module._row_result

    def flaky(*args):
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt
        return original(*args)

    monkeypatch.setattr(sweep_module, "_row_result", flaky)
    monkeypatch.setattr(sweep_module, "ROW_BLOCK", 1)  # one row a batch: interrupt mid-unit
    result = pm_dhj.sweep(grid=small_grid(), progress=False)
    assert result.interrupted
    status = result.data["m"]["status"]
    assert (status == "skipped").any() and (status == "ok").any()
    summary = write_outputs(result, tmp_path)
    assert summary["interrupted"] == "SIGINT" and (tmp_path / "sweep.csv").exists()
    pu = summary["per_unit"]["m"]
    assert pu["n_poses"] == small_grid().size == pu["n_finished"] + pu["n_skipped"]
    assert 0 < pu["n_finished"] < pu["n_poses"]
    report = (tmp_path / "report.md").read_text()
    assert f"{pu['n_finished']} of {pu['n_poses']} in m" in report
    # skipped poses have their own colour in the maps, and the legend says so
    img = mpimg.imread(tmp_path / "cond_Jdh.png")[..., :3]
    blue = np.abs(img - np.array([0x9F, 0xD8, 0xFF]) / 255).max(axis=-1) < 0.02
    assert blue.sum() > 500


def test_a_crashing_row_is_marked_and_the_sweep_goes_on(monkeypatch):
    original = sweep_module._row_result

    def crash_on_rx0(engine, poses, unit, selection, segments=None):
        if (poses[:, 3] == 0.0).any() and unit == "m":  # the batch, then that row alone
            raise RuntimeError("boom")
        return original(engine, poses, unit, selection, segments)

    monkeypatch.setattr(sweep_module, "_row_result", crash_on_rx0)
    result = pm_dhj.sweep(grid=small_grid(), progress=False)
    status = result.data["m"]["status"]
    assert np.all(status[:, :, 1] == "error") and np.all(status[1, :, 0] == "ok")
    assert "RuntimeError: boom" in result.problems["m"][(0, 0, 1, 0)]


def test_parallel_jobs_equal_serial(generic_result):
    par = pm_dhj.sweep(grid=small_grid(), progress=False, jobs=2)
    for unit in ("m", "mm"):
        assert np.array_equal(par.data[unit]["status"], generic_result.data[unit]["status"])
        ok = par.valid(unit)
        assert np.allclose(
            par.data[unit]["cond_Jdh"][ok], generic_result.data[unit]["cond_Jdh"][ok], rtol=1e-10
        )


def test_cli_end_to_end(tmp_path):
    out = tmp_path / "o"
    proc = run_cli(
        "sweep",
        "--rx",
        "-20deg:20deg:5",
        "--ry",
        "-20deg:20deg:3",
        "--z",
        "150mm",
        "--units",
        "m,mm",
        "--out",
        str(out),
        "--no-progress",
    )
    assert proc.returncode == 0, proc.stderr
    assert "unit invariance" in proc.stdout
    for name in (
        "sweep.csv",
        "summary.json",
        "report.md",
        "cond_G_m.png",
        "cond_G_mm.png",
        "cond_Jdh.png",
    ):
        assert (out / name).exists(), name
    bad = run_cli("sweep", "--rx", "-20deg:20deg:x", "--out", out)
    assert bad.returncode == 2 and "--rx" in bad.stderr and "Traceback" not in bad.stderr


def test_examples_run(tmp_path, capsys):
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import query_jdh
        import reproduce_paper
    finally:
        sys.path.pop(0)
    ev = query_jdh.main()
    assert ev.status[0] == "ok" and ev.Jdh.shape == (1, 4, 4)
    summary = reproduce_paper.main(["--coarse", "--out", str(tmp_path)])
    assert summary["unit_invariance"]["cond_Jdh_max_rel_diff_mm_vs_m"] < 1e-9
    assert (tmp_path / "cond_Jdh.png").exists()


def test_python_api_takes_loaded_and_analytic_models_and_dict_grids():
    from pm_dhj.model import BUNDLED_MODEL

    grid = {
        "z": [0.15],
        "rx": np.radians([-20.0, 15.0]),
        "ry": np.radians([-10.0, 25.0]),
        "y": [0.01],
    }
    loaded = pm_dhj.sweep(pm_dhj.load(BUNDLED_MODEL, length_unit="mm"), grid, progress=False)
    ana = pm_dhj.sweep(pm_dhj.Pm2PUS2PRS(), grid, progress=False)
    assert loaded.engine == "generic" and ana.engine == "analytic"
    for unit in ("m", "mm"):
        assert np.allclose(loaded.data[unit]["cond_Jdh"], ana.data[unit]["cond_Jdh"], rtol=1e-9)
    assert loaded.data["mm"]["q"][0, 0, 0, 0, 0] == pytest.approx(
        1e3 * loaded.data["m"]["q"][0, 0, 0, 0, 0]
    )
    with pytest.raises(pm_dhj.InputError, match="unknown axes"):
        pm_dhj.sweep(grid={"x": [0.0]}, progress=False)


def test_sweep_without_a_regular_pose_still_reports(tmp_path):
    paper = "z@1+y@(1,2); z@2+y@(2,3); z@3+y@(3,4); z@1+y@(1,4)"
    proc = run_cli(
        "sweep",
        "--engine",
        "analytic",
        "--rx",
        "-10deg:10deg:3",
        "--ry",
        "0",
        "--z",
        "150mm",
        "--selection",
        paper,
        "--out",
        str(tmp_path),
        "--no-progress",
    )
    assert proc.returncode == 0 and "Traceback" not in proc.stderr
    assert "columns v_y and v_z of S V_p coincide" in proc.stderr and "n/a" in proc.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["per_unit"]["m"]["share_invalid_selection"] == 1.0


def test_to_csv_writes_the_same_table_as_the_outputs(outputs, generic_result, tmp_path):
    out, _ = outputs
    generic_result.to_csv(tmp_path / "again.csv")
    assert (tmp_path / "again.csv").read_text() == (out / "sweep.csv").read_text()


def test_maps_share_one_cond_g_scale_and_name_their_slice(tmp_path):
    result = pm_dhj.sweep(pm_dhj.Pm2PUS2PRS(), small_grid(), progress=False)
    figs = []
    from matplotlib.figure import Figure

    real = Figure.savefig

    def keep(fig, *args, **kwargs):
        figs.append(fig)
        return real(fig, *args, **kwargs)

    Figure.savefig = keep
    try:
        pm_dhj.reports.sweep_report.plot_maps(result, tmp_path)
    finally:
        Figure.savefig = real
    limits = [fig.axes[0].collections[0].norm.vmax for fig in figs[:2]]
    assert limits[0] == limits[1]  # cond_G_m.png and cond_G_mm.png: one colour scale
    titles = [ax.get_title() for fig in figs for ax in fig.axes if ax.get_title()]
    assert len(titles) == 6 and all("z = 200 mm" in t for t in titles), titles
    assert sum(t.startswith("LTI") for t in titles) == 2
    legends = [t.get_text() for fig in figs for leg in fig.legends for t in leg.get_texts()]
    assert "skipped (not computed)" not in legends and "error" not in legends


def test_results_do_not_depend_on_the_number_of_jobs():
    """Rows of 25 poses: each is cut into segments (12, 12, 1) that are seeded on their own,
    so a row's numbers depend on the row alone, whichever process solves it."""
    grid = {
        "y": [0.0, 0.01],
        "z": [0.15],
        "rx": np.radians(np.linspace(-50, 50, 9)),
        "ry": np.radians(np.linspace(-50, 50, 25)),
    }
    one = pm_dhj.sweep(None, grid, jobs=1, progress=False)
    two = pm_dhj.sweep(None, grid, jobs=2, progress=False)
    for unit in one.units:
        a, b = one.data[unit], two.data[unit]
        assert np.array_equal(a["status"], b["status"])
        ok = a["status"] == "ok"
        assert ok.sum() > 350
        for name in ("cond_Jdh", "cond_G", "q", "GT"):
            rel = np.abs(a[name][ok] - b[name][ok]) / np.maximum(np.abs(a[name][ok]), 1e-300)
            assert np.nanmax(rel) <= 1e-13, name


def test_grid_coordinates_name_what_they_drive():
    """A keyword names the coordinate its axis drives; ``grid.<coord>`` reads that axis back,
    and a coordinate the grid does not drive is an error, not another axis's values."""
    import pickle

    from pm_dhj.core.errors import InputError

    planar = pm_dhj.Grid(
        z=[0.2], rz=[0.0, 0.1], x=[-0.1, 0.1], y=[0.0, 0.05, 0.1], coords=("z", "rz", "x", "y")
    )
    assert planar.shape == (1, 2, 2, 3)
    np.testing.assert_array_equal(planar.y, [0.0, 0.05, 0.1])
    np.testing.assert_array_equal(planar.poses()[0, 1, 0, 2], [-0.1, 0.1, 0.2, 0, 0, 0.1])
    with pytest.raises(AttributeError, match="does not drive ry"):
        planar.ry  # noqa: B018
    with pytest.raises(InputError, match="ry= is not a coordinate"):
        pm_dhj.Grid(ry=[0.1], coords=("z", "rz", "x", "y"))
    with pytest.raises(InputError, match="four distinct"):
        pm_dhj.Grid(coords=("z", "z", "x", "y"))
    again = pickle.loads(pickle.dumps(planar))
    np.testing.assert_array_equal(again.poses(), planar.poses())
    assert pm_dhj.Grid().shape == (1, 3, 101, 101)
