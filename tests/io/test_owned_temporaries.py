"""A run removes only what it can prove it wrote, and writes only through files it made
(issue 34, items 1, 6 and 17): temporary folders carry a marker with their own random token;
files are made by ``mkstemp`` and renamed into place, never written through a planted link."""

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import pytest

from pm_dhj.core.processes import OWNER_MARKER, owned_folder, pid_alive, remove_stale, worker_pool
from pm_dhj.io.atomic import atomic_folder, atomic_write_text, replacing_file
from tests.helpers import ROOT, run_cli

SMALL_SWEEP = (
    "sweep",
    "--engine",
    "analytic",
    "--rx",
    "-10deg:10deg:3",
    "--ry",
    "-10deg:10deg:3",
    "--z",
    "150mm",
    "--units",
    "m",
    "--no-progress",
)


def _killed_process_pid():
    """The pid of a process that has ended (and been reaped)."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait(timeout=30)
    assert not pid_alive(proc.pid)
    return proc.pid


def test_a_users_folders_named_like_temporaries_survive_a_sweep(tmp_path):
    out = tmp_path / "OUT"
    dead = _killed_process_pid()
    users = [
        out / ".sweep-backup",
        out / f".sweep-{dead}-abcd",  # the pattern of the old temporary names, a dead pid
        out / f".sweep-{dead}-{'0' * 32}",  # our name pattern, but no marker: not proven ours
    ]
    for folder in users:
        folder.mkdir(parents=True)
        (folder / "notes.txt").write_text("mine")
    forged = out / f".sweep-{dead}-{'1' * 32}"
    forged.mkdir()
    (forged / OWNER_MARKER).write_text(json.dumps({"pid": dead, "token": "2" * 32}))
    proc = run_cli(*SMALL_SWEEP, "--out", out)
    assert proc.returncode == 0, proc.stderr
    for folder in users:
        assert (folder / "notes.txt").read_text() == "mine", folder
    assert (forged / OWNER_MARKER).exists()  # a marker whose token is not its folder's
    assert (out / "sweep.csv").exists()


KILLED_WRITER = textwrap.dedent(
    """
    import sys, time
    from pm_dhj.io.atomic import atomic_folder
    with atomic_folder(sys.argv[1], prefix=".sweep-") as tmp:
        (tmp / "sweep.csv").write_text("half")
        print(tmp, flush=True)
        time.sleep(60)
    """
)


def _sigkilled_after_first_line(code, *args, env=None):
    """Run ``code``; SIGKILL it once it printed a line; return that line."""
    proc = subprocess.Popen(
        [sys.executable, "-c", code, *map(str, args)],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
    )
    try:
        line = proc.stdout.readline().strip()
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    assert line, "the child printed nothing"
    return Path(line)


def test_a_killed_runs_temporary_folder_is_proven_ours_and_removed(tmp_path):
    left = _sigkilled_after_first_line(KILLED_WRITER, tmp_path)
    assert left.parent == tmp_path and (left / "sweep.csv").exists()
    marker = json.loads((left / OWNER_MARKER).read_text())
    assert left.name.endswith(f"{marker['pid']}-{marker['token']}")
    with atomic_folder(tmp_path, prefix=".sweep-") as tmp:
        (tmp / "sweep.csv").write_text("whole")
    assert not left.exists()
    assert (tmp_path / "sweep.csv").read_text() == "whole"
    assert not (tmp_path / OWNER_MARKER).exists()  # the marker is never installed


def test_a_live_processs_folder_and_a_link_are_left_alone(tmp_path):
    mine = owned_folder(tmp_path, ".t-")  # this process: alive
    target = tmp_path / "elsewhere"
    target.mkdir()
    (target / "keep.txt").write_text("x")
    dead = _killed_process_pid()
    (tmp_path / f".t-{dead}-{'a' * 32}").symlink_to(target)
    assert remove_stale(tmp_path, ".t-") == []
    assert mine.is_dir() and (target / "keep.txt").exists()


def test_an_empty_folder_of_a_process_killed_before_its_marker_is_removed(tmp_path):
    empty = tmp_path / f".t-{_killed_process_pid()}-{'b' * 32}"
    empty.mkdir()
    assert remove_stale(tmp_path, ".t-") == [empty]


KILLED_POOL = textwrap.dedent(
    """
    import time
    from pm_dhj.core.processes import worker_pool
    with worker_pool(1) as pool:
        pool.apply(abs, (1,))
        print("running", flush=True)
        time.sleep(60)
    """
)


def test_a_sigkilled_pools_worker_logs_are_removed_by_the_next_pool(tmp_path, monkeypatch):
    users = tmp_path / "pm_dhj-workers-notes"
    users.mkdir()
    (users / "a.txt").write_text("mine")
    _sigkilled_after_first_line(KILLED_POOL, env={"TMPDIR": str(tmp_path)})
    left = [p for p in tmp_path.iterdir() if p.name.startswith("pm_dhj-workers-") and p != users]
    assert len(left) == 1, left
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with worker_pool(1) as pool:
        assert pool.apply(abs, (-2,)) == 2
    assert not left[0].exists()
    assert (users / "a.txt").read_text() == "mine"
    assert [p for p in tmp_path.iterdir() if p.name.startswith("pm_dhj-workers-")] == [users]


def test_the_marker_names_the_process_host_and_token(tmp_path):
    folder = owned_folder(tmp_path, ".t-")
    marker = json.loads((folder / OWNER_MARKER).read_text())
    assert marker == {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "token": folder.name.rsplit("-", 1)[1],
    }
    assert len(marker["token"]) == 32 and (folder.stat().st_mode & 0o777) == 0o700


def _plant(folder, victim):
    """Links at every name an old writer would have used for its temporary file."""
    for name in (f".page.html.tmp-{os.getpid()}", ".page.html.tmp", "page.html.tmp"):
        (folder / name).symlink_to(victim)


def test_a_write_never_goes_through_a_planted_link(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    folder = tmp_path / "DIR"
    folder.mkdir()
    _plant(folder, victim)
    atomic_write_text(folder / "page.html", "<html/>")
    assert victim.read_text() == "precious"
    assert not (folder / "page.html").is_symlink()
    assert (folder / "page.html").read_text() == "<html/>"
    # a link at the final path is replaced, not followed
    (folder / "out.csv").symlink_to(victim)
    with replacing_file(folder / "out.csv", newline="") as fh:
        fh.write("a,b\n")
    assert victim.read_text() == "precious" and not (folder / "out.csv").is_symlink()


def test_show_html_through_a_planted_link_leaves_the_victim_alone(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    folder = tmp_path / "DIR"
    folder.mkdir()
    for pid in range(os.getpid() - 5, os.getpid() + 50):  # in-process: this pid, or a near one
        (folder / f".page.html.tmp-{pid}").symlink_to(victim)
    proc = run_cli("show", "--pose", "z=150mm", "--html", folder / "page.html")
    assert proc.returncode == 0, proc.stderr
    assert victim.read_text() == "precious"
    page = folder / "page.html"
    assert not page.is_symlink() and "<html" in page.read_text().lower()


def test_a_written_file_has_the_permissions_of_a_plain_write(tmp_path):
    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "a.txt", "x")
        assert path.stat().st_mode & 0o777 == 0o644
        path.chmod(0o600)
        atomic_write_text(path, "y")
        assert path.stat().st_mode & 0o777 == 0o600
    finally:
        os.umask(mask)


def test_the_partial_design_log_refuses_a_link_put_in_its_place(tmp_path):
    from pm_dhj.reports.optimize_report import DesignLog

    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    log = DesignLog(tmp_path / "D", ["l"])
    log.path.unlink()
    log.path.symlink_to(victim)
    with pytest.raises(OSError):
        log("m", 0, {"l": 0.5}, 1.0, "ok", dict.fromkeys(_objectives(), 1.0))
    assert victim.read_text() == "precious"


def _objectives():
    from pm_dhj.reports.optimize_report import OBJECTIVES

    return OBJECTIVES
