"""Chunked sweeps on a Dask-like client: chunks streamed in as they complete, the summary the
same as an in-memory sweep's (to 1e-12), the table the same bytes."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

pytest.importorskip("pyarrow")

import pm_dhj  # noqa: E402
from pm_dhj.reports.sweep_report import write_outputs  # noqa: E402
from pm_dhj.study import chunks  # noqa: E402

GRID = {
    "z": [0.15],
    "rx": np.radians(np.linspace(-40, 40, 6)),
    "ry": np.radians(np.linspace(-40, 40, 7)),
}
KW = {"grid": GRID, "engine": "analytic", "progress": False}


class FakeClient:
    """What a ``distributed.Client`` gives the sweep: an executor (here threads, which finish
    chunks out of order), and a record of what was submitted."""

    def __init__(self):
        self.pool = ThreadPoolExecutor(3)
        self.submitted = 0

    def get_executor(self, pure=False):
        client = self

        class Counting:
            def submit(self, fn, *args):
                client.submitted += 1
                return client.pool.submit(fn, *args)

        return Counting()


def _numbers(summary):
    """Every number of a summary, by path (the floats compared with rel 1e-12)."""
    out = {}

    def walk(value, path):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(v, path + (k,))
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out[path] = float(value)

    walk({k: v for k, v in summary.items() if k != "files"}, ())
    return out


def test_client_chunks_give_the_local_summary_and_bytes(tmp_path):
    ref = write_outputs(pm_dhj.sweep(**KW), tmp_path / "local")
    client = FakeClient()
    result = pm_dhj.sweep(**KW, out=tmp_path / "dask", client=client, chunk_size=7)
    assert client.submitted == 6  # one chunk a row here
    got = write_outputs(result, tmp_path / "dask")
    a, b = _numbers(ref), _numbers(got)
    assert a.keys() == b.keys() and len(a) > 30
    for key in a:
        x, y = a[key], b[key]
        assert (np.isnan(x) and np.isnan(y)) or abs(x - y) <= 1e-12 * max(abs(x), 1e-300), key
    local, dask = (tmp_path / "local/sweep.csv"), (tmp_path / "dask/sweep.csv")
    assert local.read_bytes() == dask.read_bytes()


def test_at_most_a_window_of_chunks_in_flight(tmp_path, monkeypatch):
    """The client holds the poses of a few chunks only, never the grid's."""
    in_flight, peak = [0], [0]
    real = chunks.run_chunk

    def counted(job):
        in_flight[0] += 1
        peak[0] = max(peak[0], in_flight[0])
        try:
            return real(job)
        finally:
            in_flight[0] -= 1

    monkeypatch.setattr(chunks, "run_chunk", counted)
    pm_dhj.sweep(**KW, out=tmp_path, client=FakeClient(), chunk_size=7)
    assert 1 <= peak[0] <= 3


def test_local_cluster_gives_the_local_numbers(tmp_path):
    """A real ``local:2`` cluster (TLS, two worker processes) and the Parquet dataset."""
    pytest.importorskip("distributed")
    pq = pytest.importorskip("pyarrow.parquet")
    ref = write_outputs(pm_dhj.sweep(**KW), tmp_path / "local")
    result = pm_dhj.sweep(**KW, out=tmp_path / "d", dask="local:2", format="parquet")
    got = write_outputs(result, tmp_path / "d")
    a, b = _numbers(ref), _numbers(got)
    for key in a:
        x, y = a[key], b[key]
        assert (np.isnan(x) and np.isnan(y)) or abs(x - y) <= 1e-12 * max(abs(x), 1e-300), key
    assert pq.read_table(tmp_path / "d/sweep.parquet").num_rows == 2 * 42
