"""Signals during long work: finished rows reach disk, no worker or temporary file is left."""

import csv
import logging
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from pm_dhj.core.processes import Terminated, deferred_signals, pid_alive
from pm_dhj.io.atomic import MANIFEST, atomic_folder

SWEEP = [
    sys.executable,
    "-m",
    "pm_dhj.cli",
    "sweep",
    "--rx",
    "-50deg:50deg:101",
    "--ry",
    "-50deg:50deg:101",
    "--z",
    "150mm",
    "--jobs",
    "2",
]


def children(pid):
    """Pids whose parent is ``pid`` (from /proc)."""
    out = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            fields = dict(
                line.split(":\t", 1) for line in status.read_text().splitlines() if ":\t" in line
            )
        except OSError:
            continue
        if fields.get("PPid", "").strip() == str(pid):
            out.append(int(status.parent.name))
    return out


def wait_for(predicate, timeout=60.0, step=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return False


def start_sweep(out):
    """A parallel sweep, returned once its workers run and some rows are finished (read off the
    progress bar), so that a signal always lands mid-sweep, however loaded the machine."""
    proc = subprocess.Popen(
        SWEEP + ["--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    seen = []
    reader = threading.Thread(
        target=lambda: seen.extend(iter(lambda: proc.stderr.read(1), b"")), daemon=True
    )
    reader.start()

    def rows_done():
        counts = re.findall(rb"(\d+)/\d+ \[", b"".join(seen))
        return bool(counts) and int(counts[-1]) >= 8

    try:
        assert wait_for(lambda: len(children(proc.pid)) >= 2, timeout=120), "no workers started"
        workers = children(proc.pid)
        assert wait_for(rows_done, timeout=120), b"".join(seen)[-500:]
    except BaseException:  # never leave the sweep running behind a failed test
        proc.kill()
        proc.wait(timeout=30)
        raise
    proc.reader, proc.seen = reader, seen
    return proc, workers


def finish(proc):
    proc.wait(timeout=120)
    proc.reader.join(timeout=10)
    return b"".join(proc.seen).decode(errors="replace")


def statuses(out):
    with open(out / "sweep.csv") as fh:
        return [row["status"] for row in csv.DictReader(fh)]


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_parallel_sweep_keeps_finished_rows_and_leaves_no_worker(tmp_path, sig, code):
    out = tmp_path / "out"
    proc, workers = start_sweep(out)
    proc.send_signal(sig)
    err = finish(proc)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    assert wait_for(lambda: not any(pid_alive(w) for w in workers), timeout=10)
    seen = statuses(out)
    assert "ok" in seen and "skipped" in seen
    assert not [p for p in out.iterdir() if p.name.startswith(".sweep-")]


def test_sigkill_of_the_parent_takes_the_workers_with_it(tmp_path):
    proc, workers = start_sweep(tmp_path / "out")
    proc.kill()
    finish(proc)
    assert wait_for(lambda: not any(pid_alive(w) for w in workers), timeout=10), workers


def test_deferred_signals_hold_sigint_until_the_block_ends():
    done = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_signals():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            done.append(True)
    assert done == [True]
    with pytest.raises(Terminated):
        with deferred_signals():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)


def test_a_signal_while_writing_still_installs_every_file(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with atomic_folder(tmp_path, prefix=".t-") as tmp:
            (tmp / "a.csv").write_text("1")
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            (tmp / "b.png").write_text("2")
    assert (tmp_path / "a.csv").read_text() == "1" and (tmp_path / "b.png").exists()
    assert not list(tmp_path.glob(".t-*"))


def test_an_output_folder_holds_one_run(tmp_path):
    # a killed run's temporary folder: tests/io/test_owned_temporaries.py
    (tmp_path / "mine.txt").write_text("not pm_dhj's")
    with atomic_folder(tmp_path, prefix=".sweep-") as tmp:
        (tmp / "sweep.csv").write_text("1")
        (tmp / "selections.csv").write_text("2")
    assert (tmp_path / MANIFEST).exists()
    with atomic_folder(tmp_path, prefix=".sweep-") as tmp:
        (tmp / "sweep.csv").write_text("3")
    assert not (tmp_path / "selections.csv").exists()
    assert (tmp_path / "sweep.csv").read_text() == "3" and (tmp_path / "mine.txt").exists()


def test_sigterm_during_a_dask_optimization_prints_one_line_and_keeps_the_partial_file(tmp_path):
    out = tmp_path / "d"
    cmd = [sys.executable, "-m", "pm_dhj.cli", "optimize", "--method", "de"]
    cmd += ["--param", "l=0.5:0.8", "--param", "ra=0.1:0.25", "--budget", "20000"]
    cmd += ["--dask", "local:2", "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 90
    partial = out / "designs.partial.csv"
    while time.monotonic() < end and proc.poll() is None:
        if partial.exists() and len(partial.read_text().splitlines()) > 20:
            break
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.strip() == "pm-dhj: terminated", err
    assert len(partial.read_text().splitlines()) > 20


def _noisy_square(x):
    print(f"python says {x}", file=sys.stderr)
    os.write(2, f"C level says {x}\n".encode())
    if x == 3:
        raise ValueError("three is bad")
    return x * x


def test_worker_stderr_is_kept_and_shown_when_the_run_fails(caplog):
    from pm_dhj.core.processes import worker_pool

    with caplog.at_level(logging.INFO, logger="pm_dhj.workers"):
        with worker_pool(2) as pool:
            assert sorted(pool.map(_noisy_square, [1, 2])) == [1, 4]
    assert "python says 1" in caplog.text and "C level says 2" in caplog.text
    with pytest.raises(ValueError, match="three is bad") as info:
        with worker_pool(2) as pool:
            pool.map(_noisy_square, [3])
    assert "python says 3" in info.value.worker_output
    assert "C level says 3" in info.value.worker_output
