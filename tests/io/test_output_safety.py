"""Nothing of the user's is lost: output folders, manifests, partial files and output files
(the adversarial round of issue 24)."""

import json
import os
import stat
import sys

import pytest

import pm_dhj.study.sweep  # noqa: F401 - the module, shadowed by the function of that name
from pm_dhj.core.errors import InputError, OutputWarning
from pm_dhj.io.atomic import (
    MANIFEST,
    atomic_folder,
    check_output_file,
    check_output_folder,
    exclusive_file,
)
from tests.helpers import run_cli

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
    "--no-progress",
)
DE = (
    "optimize",
    "--method",
    "de",
    "--param",
    "l=0.6:0.75",
    "--rx",
    "-20deg:20deg:3",
    "--ry",
    "-20deg:20deg:3",
    "--z",
    "150mm",
    "--units",
    "m",
    "--no-progress",
)


def test_ctrl_c_in_the_selection_study_keeps_the_finished_sweep(tmp_path, monkeypatch):
    def interrupted(*_):
        raise KeyboardInterrupt

    monkeypatch.setattr(sys.modules["pm_dhj.study.sweep"], "study", interrupted)
    proc = run_cli(*SMALL_SWEEP, "--selection", "all", "--out", tmp_path / "D")
    assert proc.returncode == 130, proc.stderr
    csv = (tmp_path / "D" / "sweep.csv").read_text()
    assert "skipped" not in csv and len(csv.splitlines()) == 1 + 2 * 9
    assert "selection study" in proc.stderr
    assert not (tmp_path / "D" / "selections.csv").exists()


@pytest.mark.parametrize(
    "bad, needle",
    [
        (("--budget", "100001"), "--budget 100001"),
        (("--budget", "0"), "--budget 0"),
        (("--units", "m,km"), "km"),
        (("--seed", "-1"), "--seed -1"),
    ],
)
def test_a_refused_rerun_leaves_an_interrupted_optimization_alone(tmp_path, bad, needle):
    out = tmp_path / "D"
    out.mkdir()
    partial = out / "designs.partial.csv"
    partial.write_text("unit,evaluation\nm,0\nm,1\n")
    before = partial.read_text()
    proc = run_cli(*[a for a in DE if a not in ("--units", "m")], *bad, "--out", out)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and needle in lines[0], proc.stderr
    assert partial.read_text() == before and sorted(p.name for p in out.iterdir()) == [
        "designs.partial.csv"
    ]


def test_a_second_optimization_never_touches_the_first_ones_partial_file(tmp_path):
    out = tmp_path / "D"
    out.mkdir()
    other = out / "designs.partial.csv"
    other.write_text("unit,evaluation\nm,0\n")
    proc = run_cli(*DE, "--budget", "12", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert other.read_text() == "unit,evaluation\nm,0\n"
    assert not (out / "designs.partial-2.csv").exists()  # this run's own, gone when done
    assert 2 < len((out / "designs.csv").read_text().splitlines()) <= 13


def test_each_run_gets_its_own_partial_file(tmp_path):
    with exclusive_file(tmp_path, "designs.partial.csv") as a:
        with exclusive_file(tmp_path, "designs.partial.csv") as b:
            assert os.path.basename(a.name) == "designs.partial.csv"
            assert os.path.basename(b.name) == "designs.partial-2.csv"


def test_an_unusable_out_is_refused_before_any_computation(tmp_path, monkeypatch):
    def never(*_, **__):
        raise AssertionError("computed before checking --out")

    monkeypatch.setattr("pm_dhj.cli.sweep.sweep", never)
    (tmp_path / "file").write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    for out, needle in (
        (tmp_path / "file" / "sub", "is not a folder"),
        (tmp_path / "dangling", "symbolic link to nothing"),
        (tmp_path / "file", "exists and is not a folder"),
    ):
        proc = run_cli(*SMALL_SWEEP, "--out", out)
        assert proc.returncode == 2 and needle in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr


def test_an_unwritable_out_is_refused(tmp_path, monkeypatch):
    def read_only(*_, **__):
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr("tempfile.mkdtemp", read_only)
    with pytest.raises(InputError, match="cannot write there .Read-only file system"):
        check_output_folder(tmp_path / "new" / "deeper")
    assert not (tmp_path / "new").exists()  # the check leaves nothing behind


def test_html_and_model_outputs_refuse_special_files(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    (tmp_path / "link").symlink_to(tmp_path / "target")
    (tmp_path / "folder").mkdir()
    for path in (fifo, tmp_path / "link", tmp_path / "folder"):
        with pytest.raises(InputError, match="--html"):
            check_output_file(path, "--html")
    proc = run_cli("show", "--pose", "z=150mm", "--html", fifo)
    assert proc.returncode == 2 and "not a regular file" in proc.stderr
    proc = run_cli("model", "2pus-2prs", "-o", fifo)
    assert proc.returncode == 2 and "not a regular file" in proc.stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert check_output_file(tmp_path / "new.html", "--html").name == "new.html"


@pytest.mark.parametrize("manifest", [["..", "", "sub", ".", "a/b"], "ab", {"a": 1}, 7])
def test_a_hostile_manifest_deletes_nothing_and_is_rewritten(tmp_path, manifest):
    out = tmp_path / "D"
    (out / "sub").mkdir(parents=True)
    for name in ("a", "b"):
        (out / name).write_text(name)
    (out / MANIFEST).write_text(json.dumps(manifest))
    for _ in range(2):
        with atomic_folder(out) as tmp:
            (tmp / "result.csv").write_text("1")
    assert (out / "a").exists() and (out / "b").exists() and (out / "sub").is_dir()
    assert json.loads((out / MANIFEST).read_text()) == ["result.csv"]


def test_only_regular_files_of_the_previous_run_are_removed(tmp_path):
    out = tmp_path / "D"
    with atomic_folder(out) as tmp:
        (tmp / "old.csv").write_text("1")
        (tmp / "keep.csv").write_text("1")
    (out / "keep.csv").unlink()
    (out / "keep.csv").mkdir()  # the user's folder now has that name
    with atomic_folder(out) as tmp:
        (tmp / "new.csv").write_text("1")
    assert not (out / "old.csv").exists() and (out / "keep.csv").is_dir()


def test_a_users_file_with_an_outputs_name_is_kept_aside(tmp_path):
    out = tmp_path / "D"
    out.mkdir()
    (out / "report.md").write_text("my notes")
    with pytest.warns(OutputWarning, match="report.md was not written by pm_dhj"):
        with atomic_folder(out) as tmp:
            (tmp / "report.md").write_text("ours")
    assert (out / "report.md.user").read_text() == "my notes"
    assert (out / "report.md").read_text() == "ours"
    with atomic_folder(out) as tmp:  # our own file of the last run is simply replaced
        (tmp / "report.md").write_text("ours again")
    assert not (out / "report.md.user-2").exists()


def test_the_cli_prints_the_kept_file_as_one_warning_line(tmp_path):
    out = tmp_path / "D"
    out.mkdir()
    (out / "report.md").write_text("my notes")
    proc = run_cli(*SMALL_SWEEP, "--units", "m", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "pm-dhj: warning: " in proc.stderr and "kept as report.md.user" in proc.stderr


def test_a_full_disk_names_the_output(tmp_path, monkeypatch):
    def full(*_, **__):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("pm_dhj.reports.sweep_report.write_csv", full)
    proc = run_cli(*SMALL_SWEEP, "--units", "m", "--out", tmp_path / "D")
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"pm-dhj: error: {tmp_path / 'D'}: No space left on device"
