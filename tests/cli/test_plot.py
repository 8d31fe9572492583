"""``pm-dhj plot DATASET --slice``: maps of a Parquet dataset, read by slices."""

import numpy as np
import pytest

pytest.importorskip("pyarrow")

import pm_dhj  # noqa: E402
from pm_dhj.cli.plot import dataset_folder, slice_values, sliced_result  # noqa: E402
from pm_dhj.core.errors import InputError  # noqa: E402
from pm_dhj.io.parquet import dataset_grid  # noqa: E402
from pm_dhj.reports.sweep_report import write_outputs  # noqa: E402
from tests.helpers import run_cli  # noqa: E402

GRID = {
    "y": [0.0, 0.01],
    "z": [0.12, 0.15, 0.18],
    "rx": np.radians(np.linspace(-40, 40, 5)),
    "ry": np.radians(np.linspace(-40, 40, 6)),
}


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    kw = {"grid": GRID, "engine": "analytic", "progress": False}
    write_outputs(pm_dhj.sweep(**kw, out=out, format="parquet", chunk_size=12), out)
    return pm_dhj.sweep(**kw), out


def test_a_slice_is_the_sweeps_map_at_those_values(swept):
    whole, out = swept
    folder = dataset_folder(str(out))
    meta = dataset_grid(folder)
    assert meta["coords"] == list(whole.grid.coords)
    fixed = slice_values(["y=10mm", "z=180mm"], meta["coords"], meta["axes"])
    assert fixed == {"y": 0.01, "z": 0.18}
    part = sliced_result(folder, fixed, meta)
    for unit in ("m", "mm"):
        for name in ("cond_G", "cond_Jdh", "lti"):
            got, ref = part.data[unit][name][0, 0], whole.data[unit][name][1, 2]
            np.testing.assert_allclose(got, ref, rtol=1e-12, equal_nan=True)
        assert (part.data[unit]["status"][0, 0] == whole.data[unit]["status"][1, 2]).all()


def test_a_value_off_the_grid_is_refused(swept):
    _, out = swept
    meta = dataset_grid(dataset_folder(str(out)))
    with pytest.raises(InputError, match="no value of the grid"):
        slice_values(["z=130mm"], meta["coords"], meta["axes"])
    with pytest.raises(InputError, match="outer axes"):
        slice_values(["rx=0"], meta["coords"], meta["axes"])


def test_cli_writes_the_maps(swept, tmp_path):
    _, out = swept
    proc = run_cli(
        "plot", str(out / "sweep.parquet"), "--slice", "z=150mm", "--out", str(tmp_path / "maps")
    )
    assert proc.returncode == 0, proc.stderr
    names = sorted(p.name for p in (tmp_path / "maps").glob("*.png"))
    assert names == ["cond_G_m.png", "cond_G_mm.png", "cond_Jdh.png", "lti.png"]
    bad = run_cli("plot", str(tmp_path), "--out", str(tmp_path / "x"))
    assert bad.returncode == 2 and "no sweep's Parquet dataset" in bad.stderr
