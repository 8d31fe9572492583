"""The project's own adversarial suite: hostile CLI input, hostile API calls, fuzzed model files
and signals sent to running commands.

    python -m tests.adversarial.suite [--cli N] [--api N] [--fuzz N] [--signals N] [--seed S]

Every trial must end cleanly:

* CLI: exit code 0 or 2, at most one ``pm-dhj: error:`` line, never a traceback or a hang;
* API: a result, or a :class:`~pm_dhj.core.errors.PmDhjError` (never another exception);
* fuzzed models: ``load`` succeeds or raises a ``PmDhjError``; a loaded model evaluates at its
  home pose to a known status with finite numbers where ``ok``;
* signals (SIGINT, SIGTERM, SIGKILL at a random moment of ``sweep --jobs 2``): the expected exit
  code, no worker alive afterwards, ``sweep.csv`` complete for SIGINT/SIGTERM, and no temporary
  folder left once the next run has gone through the same ``--out``.

The last line reads ``cli=<n> api=<n> fuzzed=<n> signals=<n> failures=<n>``; the failures are
listed above it. ``tests/adversarial/test_smoke.py`` runs a small sample in CI.
"""

import argparse
import contextlib
import copy
import io
import itertools
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from lxml import etree

import pm_dhj
from pm_dhj.cli import build_parser, main
from pm_dhj.core.errors import PmDhjError
from pm_dhj.dhj.evaluate import STATUSES as EVALUATION_STATUSES
from pm_dhj.model import MECHANISMS
from pm_dhj.model.registry import BUNDLED_MJCF
from tests.helpers import GEPETTO

GEPETTO_DELTA = GEPETTO / "robot_delta" / "robot.urdf"

HOSTILE = [
    "",
    "-",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-1",
    "abc",
    "1:2",
    "1:2:0",
    "1:2:1e9",
    "1:2:3:4",
    "deg",
    "5mm",
    "10deg",
    "ü",
    "1,2,3",
    "9" * 400,
    "y=1e400",
    "x@",
    "x@(1,1)",
    "q@1",
    "x@99",
    "1e300*x@1",
    ";;;;",
    "z=nan",
    "rx=50",
    "-50:50:3",
    "1e200:1e201:2",
    "0:0:1000000000",
    "m,m",
    "km",
    "2pus-2prs",
    "../nowhere",
    "erd:nope",
    "erd:ur5",
    "p1=1,2,nan",
    "shoulder_lift_joint=0:1:3",
]
"""Values put in place of one option's value (or as an extra word)."""

STATUSES = set(EVALUATION_STATUSES)
TIMEOUT_S = 120

MODEL_VALUES = HOSTILE + [
    "1e299 0 0",
    "0 0",
    "1 2 3",
    "1 2 3 4",
    "0.0 0.0 1.0",
    "-0.5 0.2 9",
    "rod_1",
    "platform",
    "base",
    "slider_2",
    "floating",
    "fixed",
    "continuous",
    "spherical",
    "rigid",
    "TyTzRxRy",
    "TzRxRy",
    "Tq",
    "x@1",
]
"""Values a fuzzed model file's attributes take: hostile numbers and names of its own kind."""


def _plot_dataset(tmp):
    """A tiny Parquet sweep for ``pm-dhj plot`` (made once per folder)."""
    folder = tmp / "dataset"
    if not folder.exists():
        from pm_dhj.reports.sweep_report import write_outputs
        from pm_dhj.study.sweep import sweep

        grid = {"z": [0.15], "rx": [-0.17, 0.0, 0.17], "ry": [-0.1, 0.0, 0.1]}
        result = sweep(grid=grid, engine="analytic", progress=False, out=folder, format="parquet")
        write_outputs(result, folder)
    return folder


def base_args(command, tmp):
    """A valid, quick invocation of each subcommand (tiny grids, pages instead of servers)."""
    small = ["--rx", "-10deg:10deg:3", "--ry", "0", "--z", "150mm"]
    return {
        "jacobian": ["--pose", "y=5mm,z=150mm,rx=10deg,ry=-15deg"],
        "selections": ["--pose", "y=5mm,z=150mm,rx=10deg,ry=-15deg", "--top", "2"],
        "sweep": ["--engine", "analytic", *small, "--out", str(tmp / "sweep"), "--no-progress"],
        "show": ["--pose", "y=5mm,z=150mm,rx=10deg", "--html", str(tmp / "show.html")],
        "model": ["2pus-2prs", "-o", str(tmp / "m.urdf")],
        "info": [str(MECHANISMS["3-prs"].urdf)],
        "robots": [],
        "plot": [str(_plot_dataset(tmp)), "--slice", "z=150mm", "--out", str(tmp / "maps")],
        "accuracy": ["--pose", "y=5mm,z=150mm,rx=10deg", "--resolution", "1um",
                     "--tolerance", "l=0.1mm"],
        "compare": ["--engine", "analytic", "--rx", "0:10deg:2", "--ry", "0"],
        "optimize": [
            "--ra",
            "150mm:250mm:2",
            "--rx",
            "0:10deg:2",
            "--ry",
            "0",
            "--out",
            str(tmp / "designs"),
            "--no-progress",
        ],
    }[command]


def other_inputs(command, tmp):
    """Valid invocations on the other inputs: a serial arm of example-robot-data, the MJCF."""
    arm = ["--model", "erd:ur5", "--q", "0.1,-1.2,1.0,-0.5,0.3,0.2"]
    mjcf = ["--model", str(BUNDLED_MJCF), "--pose", "y=5mm,z=150mm,rx=10deg,ry=-15deg"]
    redundant = ["--model", "4-rrr", "--pose", "x=5mm,y=-5mm,rz=5deg"]
    delta = ["--model", "delta", "--pose", "x=5mm,y=-5mm,z=350mm"]
    gepetto = ["--model", str(GEPETTO_DELTA), "--pose", "y=-1.06354mm,z=-58.35mm"]
    return {
        "jacobian": [
            arm + ["--point", "p1=0.1,0,0", "--point", "p2=0,0.1,0"],
            mjcf,
            redundant,
            delta,
            *([gepetto] if GEPETTO.is_dir() else []),
        ],
        "selections": [arm + ["--top", "2"]],
        "sweep": [arm + ["--joint", "2=-2:-1:3", "--out", str(tmp / "arm"), "--no-progress"]],
        "compare": [arm],
    }.get(command, [])


def cli_cases(rng, count, tmp):
    """``count`` argument lists: one option of a valid call given a hostile value."""
    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    cases = []
    for command, sub in subs.items():
        options = [
            a.option_strings[-1]
            for a in sub._actions
            if a.option_strings and a.nargs != 0 and a.option_strings[-1] not in ("--help",)
        ]
        for option, base, value in itertools.product(
            options, [base_args(command, tmp), *other_inputs(command, tmp)], HOSTILE
        ):
            args = list(base)
            if option == "--html" and command == "sweep":
                args = args + ["--meshcat"]
            if option in args:
                args[args.index(option) + 1] = value
            else:
                args = args + [option, value]
            cases.append([command, *args])
    picked = rng.choice(len(cases), size=min(count, len(cases)), replace=False)
    return [cases[i] for i in sorted(picked)]


@contextlib.contextmanager
def working_directory(folder):
    """Run the block in ``folder`` (``contextlib.chdir`` exists only from Python 3.11)."""
    previous = os.getcwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(previous)


@contextlib.contextmanager
def alarm(seconds):
    def hang(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, hang)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(args):
    """``main(args)`` in this process: None if it ended cleanly, else why not."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with alarm(TIMEOUT_S), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(args)
    except SystemExit as exc:
        code = exc.code
    except BaseException as exc:  # the point: anything but a clean exit is a failure
        return f"{type(exc).__name__}: {exc}"
    errors = [ln for ln in err.getvalue().splitlines() if ln.startswith("pm-dhj: error:")]
    if code not in (0, 2, None) and not (args[0] == "sweep" and code == 130):
        return f"exit code {code}: {err.getvalue()[-300:]}"
    if code == 2 and len(errors) != 1 and "usage:" not in err.getvalue():
        return f"exit 2 without one error line: {err.getvalue()[-300:]}"
    return None


def api_cases(rng, count):
    """Hostile calls of the public API, as zero-argument callables."""
    model = pm_dhj.Pm2PUS2PRS()
    values = [np.nan, np.inf, -1.0, 0.0, 1e308, 1e-320, 1j, "0.2", None, [], [[1, 2]], True]
    calls = []
    for v in values:
        calls += [
            (f"Pm2PUS2PRS(ra={v!r})", lambda v=v: pm_dhj.Pm2PUS2PRS(ra=v)),
            (f"evaluate(poses={v!r})", lambda v=v: pm_dhj.evaluate(model, v)),
            (f"evaluate(rx={v!r})", lambda v=v: pm_dhj.evaluate(model, [[0, 0, 0.15, v, 0, 0]])),
            (
                f"evaluate(selection={v!r})",
                lambda v=v: pm_dhj.evaluate(model, [[0, 0, 0.15, 0, 0, 0]], v),
            ),
            (f"query(pose={v!r})", lambda v=v: pm_dhj.query(model, pose=v)),
            (f"query(pose={{'z': {v!r}}})", lambda v=v: pm_dhj.query(model, pose={"z": v})),
            (f"sweep(grid rx={v!r})", lambda v=v: pm_dhj.sweep(model, {"rx": v}, progress=False)),
            (
                f"sweep(units={v!r})",
                lambda v=v: pm_dhj.sweep(model, {"rx": [0.0]}, units=v, progress=False),
            ),
            (
                f"sweep(jobs={v!r})",
                lambda v=v: pm_dhj.sweep(model, {"rx": [0.0]}, jobs=v, progress=False),
            ),
            (
                f"design_study(ra={v!r})",
                lambda v=v: pm_dhj.design_study(
                    "2pus-2prs", {"ra": v}, {"rx": [0.0]}, progress=False
                ),
            ),
            (
                f"compile_selection({v!r})",
                lambda v=v: pm_dhj.compile_selection(v, np.zeros((1, 4, 3)), model.motion),
            ),
        ]
    picked = rng.choice(len(calls), size=min(count, len(calls)), replace=False)
    return [calls[i] for i in sorted(picked)]


def run_api(call):
    try:
        with alarm(TIMEOUT_S):
            call()
    except PmDhjError:
        return None
    except BaseException as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


def mutate(rng, tree):
    """A copy of ``tree`` with 1-3 random deletions, hostile attributes or texts, duplicates,
    or cut."""
    tree = copy.deepcopy(tree)
    elements = list(tree.getroot().iter(etree.Element))[1:]
    for _ in range(rng.integers(1, 4)):
        element = elements[rng.integers(len(elements))]
        kind = rng.choice(["delete", "attribute", "duplicate", "truncate", "text"])
        if kind == "delete" and element.getparent() is not None:
            element.getparent().remove(element)
        elif kind == "attribute" and element.attrib:
            name = sorted(element.attrib)[rng.integers(len(element.attrib))]
            element.set(name, str(rng.choice(MODEL_VALUES)))
        elif kind == "duplicate" and element.getparent() is not None:
            element.getparent().append(copy.deepcopy(element))
        elif kind == "text" and (element.text or "").strip():  # SDF keeps numbers in texts
            count = len(element.text.split())
            element.text = " ".join(str(rng.choice(MODEL_VALUES)) for _ in range(count))
        elif kind == "truncate":
            text = etree.tostring(tree).decode()
            return text[: rng.integers(len(text))]
    return etree.tostring(tree).decode()


def run_fuzz(path):
    try:
        with alarm(TIMEOUT_S):
            clm = pm_dhj.load(path)
            if clm.platform is None:
                return None
            ev = pm_dhj.evaluate(clm, clm.home_pose[None])
    except PmDhjError:
        return None
    except BaseException as exc:
        return f"{type(exc).__name__}: {exc}"
    if ev.status[0] not in STATUSES:
        return f"unknown status {ev.status[0]!r}"
    if ev.status[0] == "ok" and not np.all(np.isfinite(ev.Jdh[0])):
        return "ok pose with non-finite J_dh"
    return None


def children(pid):
    out = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            text = status.read_text()
        except OSError:
            continue
        if f"\nPPid:\t{pid}\n" in text:
            out.append(int(status.parent.name))
    return out


def alive(pid):
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.split(")")[-1].split()[0] != "Z"


def _complete(out):
    """True if ``out`` holds a sweep whose every pose was computed."""
    try:
        return "skipped" not in (out / "sweep.csv").read_text()
    except OSError:
        return False


def signal_trial(rng, tmp):
    """``sweep --jobs 2`` stopped at a random moment by a random signal: None if clean."""
    out = tmp / f"sig{rng.integers(1 << 30)}"
    cmd = [
        sys.executable,
        "-m",
        "pm_dhj.cli",
        "sweep",
        "--rx",
        "-50deg:50deg:61",
        "--ry",
        "-50deg:50deg:61",
        "--z",
        "150mm",
        "--jobs",
        "2",
        "--no-progress",
        "--out",
        str(out),
    ]
    sig = [signal.SIGINT, signal.SIGTERM, signal.SIGKILL][rng.integers(3)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 60
    while len(children(proc.pid)) < 2 and time.monotonic() < end and proc.poll() is None:
        time.sleep(0.05)
    workers = children(proc.pid)
    time.sleep(float(rng.uniform(0.0, 2.5)))
    if proc.poll() is None:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=TIMEOUT_S)
    if "Traceback" in err:
        return f"{sig.name}: traceback {err[-300:]}"
    expected = {signal.SIGINT: (130, 0), signal.SIGTERM: (143, 0), signal.SIGKILL: (-9, 0)}[sig]
    # a signal that lands after the work is done, while Python shuts down, ends it by that signal
    late = proc.returncode == -sig and _complete(out)
    if proc.returncode not in expected and not late:
        return f"{sig.name}: exit code {proc.returncode}"
    time.sleep(1.0)
    if any(alive(w) for w in workers):
        return f"{sig.name}: a worker survived its parent"
    if sig != signal.SIGKILL and not (out / "sweep.csv").exists():
        return f"{sig.name}: no sweep.csv"
    follow = subprocess.run(
        [
            sys.executable,
            "-m",
            "pm_dhj.cli",
            "sweep",
            "--engine",
            "analytic",
            "--rx",
            "0",
            "--ry",
            "0",
            "--z",
            "150mm",
            "--no-progress",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    left = [p.name for p in out.iterdir() if p.name.startswith(".sweep-")] if out.exists() else []
    if follow.returncode != 0 or left:
        return f"{sig.name}: the next run left {left} (exit {follow.returncode})"
    return None


def run_suite(cli=170, api=90, fuzz=2000, signals=12, seed=0, log=print):
    rng = np.random.default_rng(seed)
    failures, counts = [], {}
    with tempfile.TemporaryDirectory() as folder, working_directory(folder):
        # a hostile value in --out or -o names a relative path: it lands here, not in the checkout
        tmp = Path(folder)
        cases = cli_cases(rng, cli, tmp)
        failures += [f"cli {c}: {r}" for c in cases if (r := run_cli(c))]
        counts["cli"] = len(cases)
        calls = api_cases(rng, api)
        failures += [f"api {label}: {r}" for label, c in calls if (r := run_api(c))]
        counts["api"] = len(calls)
        trees = [etree.parse(str(m.urdf)) for m in MECHANISMS.values()]
        for k in range(fuzz):
            path = tmp / f"fuzz{k % 10}.urdf"
            path.write_text(mutate(rng, trees[k % len(trees)]))
            if r := run_fuzz(path):
                failures.append(f"fuzz #{k}: {r}\n{path.read_text()[:200]}")
        counts["fuzzed"] = fuzz
        failures += [f"signal #{k}: {r}" for k in range(signals) if (r := signal_trial(rng, tmp))]
        counts["signals"] = signals
    for f in failures:
        log(f"FAIL {f}")
    log(" ".join(f"{k}={v}" for k, v in counts.items()) + f" failures={len(failures)}")
    return counts, failures


def cli_main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name, default in (("cli", 170), ("api", 90), ("fuzz", 2000), ("signals", 12), ("seed", 0)):
        parser.add_argument(f"--{name}", type=int, default=default)
    args = parser.parse_args()
    _, failures = run_suite(args.cli, args.api, args.fuzz, args.signals, args.seed)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(cli_main())
