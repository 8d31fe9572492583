"""Chunked sweeps (out=): the Parquet dataset, the workers' CSV parts, the summary, resume."""

import csv
import json

import numpy as np
import pytest

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

import pm_dhj  # noqa: E402
from pm_dhj.core.errors import InputError  # noqa: E402
from pm_dhj.reports.sweep_report import write_outputs  # noqa: E402
from pm_dhj.study import chunks  # noqa: E402

GRID = {
    "z": [0.12, 0.18],
    "rx": np.radians(np.linspace(-45, 45, 7)),
    "ry": np.radians(np.linspace(-45, 45, 9)),
}
KW = {"grid": GRID, "engine": "analytic", "progress": False}


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The in-memory sweep and its files (the single writer): the reference."""
    out = tmp_path_factory.mktemp("whole")
    result = pm_dhj.sweep(**KW)
    return result, write_outputs(result, out), out


def _csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _close(a, b, rel=1e-12):
    if a is None or b is None:
        return a is b
    if np.isinf(a) or np.isinf(b):
        return a == b
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def _same_summary(a, b):
    """Every number of two summaries equal to ``rel`` 1e-12 (text and counts exactly)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for key in a:
            _same_summary(a[key], b[key])
    elif isinstance(a, float) and isinstance(b, float):
        assert (np.isnan(a) and np.isnan(b)) or _close(a, b), (a, b)
    elif isinstance(a, list) and a and isinstance(a[0], (dict, float)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same_summary(x, y)
    else:
        assert a == b


def _strip(summary):
    return {k: v for k, v in summary.items() if k != "files"}


def test_parquet_has_the_csv_columns_typed(whole, tmp_path):
    result, _, out = whole
    chunked = pm_dhj.sweep(**KW, out=tmp_path, format="parquet", chunk_size=20)
    summary = write_outputs(chunked, tmp_path)
    assert "sweep.parquet" in summary["files"] and not (tmp_path / "sweep.csv").exists()
    table = pq.read_table(tmp_path / "sweep.parquet")
    header, rows = _csv(out / "sweep.csv")
    assert table.schema.names == header
    assert table.num_rows == len(rows)
    for name in header:
        column = table.column(name).to_pylist()
        field = table.schema.field(name).type
        k = header.index(name)
        if name in ("unit", "status", "singularity", "problem"):
            assert field == pa.string() and column == [r[k] for r in rows], name
        elif name == "singular":
            assert column == [int(r[k]) for r in rows]
        else:
            assert field == pa.float64(), name
            for value, row in zip(column, rows):
                text = row[k]
                if text == "":  # an undefined transmission index: null, not a number
                    assert value is None, name
                elif np.isnan(float(text)):
                    assert np.isnan(value)
                else:
                    assert _close(value, float(text)), (name, value, text)


def test_workers_write_the_same_csv_bytes_and_summary(whole, tmp_path):
    result, summary, out = whole
    chunked = pm_dhj.sweep(**KW, out=tmp_path, jobs=2, chunk_size=27)
    assert chunked.written is not None and "pose" not in chunked.data["m"]  # columns only
    got = write_outputs(chunked, tmp_path)
    assert (tmp_path / "sweep.csv").read_bytes() == (out / "sweep.csv").read_bytes()
    _same_summary(_strip(summary), _strip(got))
    assert not (tmp_path / chunks.STORE_NAME).exists()  # complete: the parts are merged


def test_an_interrupted_run_resumes_to_the_full_result(whole, tmp_path, monkeypatch):
    result, summary, out = whole
    real, calls = chunks.run_chunk, []

    def stop_at_three(job):
        calls.append(job.chunk)
        if job.chunk == 3 and calls.count(3) == 1:
            raise KeyboardInterrupt
        return real(job)

    monkeypatch.setattr(chunks, "run_chunk", stop_at_three)
    partial = pm_dhj.sweep(**KW, out=tmp_path, chunk_size=18)
    assert partial.interrupted == "SIGINT"
    first = write_outputs(partial, tmp_path)
    kept = json.loads((tmp_path / chunks.STORE_NAME / chunks.MANIFEST_NAME).read_text())
    assert sorted(kept["chunks"]) == ["0", "1", "2"]
    assert 0 < first["per_unit"]["m"]["n_skipped"] < result.grid.size
    header, rows = _csv(tmp_path / "sweep.csv")
    assert len(rows) == 2 * result.grid.size and rows[-1][header.index("status")] == "skipped"
    calls.clear()
    calls.append(3)  # chunk 3 was refused once: now it runs
    done = pm_dhj.sweep(**KW, out=tmp_path, chunk_size=18, resume=True)
    assert not done.interrupted and 3 in calls[1:]
    assert not {0, 1, 2} & set(calls)  # the chunks kept are not computed again
    got = write_outputs(done, tmp_path)
    assert (tmp_path / "sweep.csv").read_bytes() == (out / "sweep.csv").read_bytes()
    _same_summary(_strip(summary), _strip(got))


def test_resume_of_parquet_keeps_the_files_written(tmp_path, monkeypatch):
    full = tmp_path / "full"
    write_outputs(pm_dhj.sweep(**KW, out=full, format="parquet", chunk_size=18), full)
    part = tmp_path / "part"
    real = chunks.run_chunk

    def stop(job):
        if job.chunk == 2:
            raise KeyboardInterrupt
        return real(job)

    monkeypatch.setattr(chunks, "run_chunk", stop)
    assert pm_dhj.sweep(**KW, out=part, format="parquet", chunk_size=18).interrupted
    before = sorted(p.name for p in (part / "sweep.parquet").iterdir())
    monkeypatch.setattr(chunks, "run_chunk", real)
    write_outputs(pm_dhj.sweep(**KW, out=part, format="parquet", chunk_size=18, resume=True), part)
    after = sorted(p.name for p in (part / "sweep.parquet").iterdir())
    assert set(before) < set(after)
    a, b = pq.read_table(full / "sweep.parquet"), pq.read_table(part / "sweep.parquet")
    assert a.schema == b.schema and a.num_rows == b.num_rows
    for name in a.schema.names:
        x, y = a.column(name).to_pylist(), b.column(name).to_pylist()
        if a.schema.field(name).type == pa.float64():
            x, y = np.array(x, dtype=float), np.array(y, dtype=float)
            np.testing.assert_allclose(x, y, rtol=1e-12, equal_nan=True)
        else:
            assert x == y


def test_resume_refuses_another_sweep(tmp_path):
    pm_dhj.sweep(**KW, out=tmp_path, chunk_size=18)
    other = dict(KW, grid=dict(GRID, z=[0.13, 0.18]))
    with pytest.raises(InputError, match="another sweep") as info:
        pm_dhj.sweep(**other, out=tmp_path, chunk_size=18, resume=True)
    assert info.value.param == "resume"


def test_streaming_options_need_out():
    with pytest.raises(InputError, match="out="):
        pm_dhj.sweep(**KW, format="parquet")


def test_the_store_is_no_link(tmp_path):
    target = tmp_path / "elsewhere"
    target.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / chunks.STORE_NAME).symlink_to(target)
    with pytest.raises(InputError, match="link"):
        pm_dhj.sweep(**KW, out=out)
    assert not any(target.iterdir())


def test_chunk_rows_are_the_grid_rows():
    grid = pm_dhj.study.as_grid(GRID, None)
    rows = list(grid.rows())
    got = chunks.chunk_rows(grid, 3, 9)
    for (i, p), (j, q) in zip(rows[3:9], got):
        assert i == j and np.array_equal(p, q)


def test_cli_jobs_2_writes_the_bytes_of_jobs_1(tmp_path):
    from tests.helpers import run_cli

    flags = ["sweep", "--engine", "analytic", "--z", "150mm", "--rx", "-40deg:40deg:9"]
    flags += ["--ry", "-40deg:40deg:11", "--no-progress"]
    one = run_cli(*flags, "--jobs", "1", "--out", str(tmp_path / "one"))
    two = run_cli(*flags, "--jobs", "2", "--out", str(tmp_path / "two"))
    assert one.returncode == 0 and two.returncode == 0, two.stderr
    assert one.stdout.replace("one", "two") == two.stdout
    a, b = (tmp_path / "one/sweep.csv").read_bytes(), (tmp_path / "two/sweep.csv").read_bytes()
    assert a == b
    assert not (tmp_path / "two" / chunks.STORE_NAME).exists()
    bad = run_cli(*flags, "--format", "parquet", "--selection", "all", "--out", str(tmp_path))
    assert bad.returncode == 2 and "--selection all" in bad.stderr
