"""Meshcat views: exported pages rendered in a real browser, the live server's hygiene."""

import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import meshcat
import numpy as np
import pytest

from pm_dhj.cli import main
from pm_dhj.viz import colours
from pm_dhj.viz import server as viz_server
from pm_dhj.viz.colours import ColorScale
from pm_dhj.viz.page import RecordingWindow
from pm_dhj.viz.server import (
    LoopbackApplication,  # noqa: F401  (imported by the child too)
    ViewerError,
)
from tests.viz.browser import count_color, dump_dom, needs_chromium, screenshot

GOOD = "y=0,z=150mm,rx=50deg,ry=0deg"  # cond(J_dh) ~ 7
POOR = "y=0,z=150mm,rx=20deg,ry=-30deg"  # cond(J_dh) ~ 162


def show_html(tmp_path, pose, name):
    out = tmp_path / f"{name}.html"
    assert main(["show", "--pose", pose, "--html", str(out)]) == 0
    return out


def cond_of(capsys, pose):
    import json

    main(["jacobian", "--pose", pose, "--json"])
    return json.loads(capsys.readouterr().out)["cond_Jdh"]


def test_color_scale_and_recording_window():
    scale = ColorScale(1, 1000)
    assert scale.position(1) == 0 and scale.position(1000) == 1 and scale.position(1e9) == 1
    assert (
        scale.rgb(np.inf) == colours.SINGULAR_RGB
        and scale.rgb(5, "unreachable") == colours.UNREACHABLE_RGB
    )
    assert scale.rgb(10) != scale.rgb(500)
    import meshcat

    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    vis["a"].set_transform(np.eye(4))
    vis["a"].set_transform(2 * np.eye(4))
    vis["b/c"].set_property("visible", False)
    vis["b"].delete()
    assert len(window.commands) == 1 and "handle_command_bytearray" in window.scene_script()


def test_exported_page_is_self_contained(tmp_path):
    text = show_html(tmp_path, GOOD, "good").read_text()
    assert "<script src=" not in text and "MeshCat.Viewer" in text and "pm-legend" in text
    assert "viewer.connect" not in text  # no server needed


@needs_chromium
def test_browser_shows_the_colour_of_the_condition_number(tmp_path, capsys):
    scale = ColorScale(1, 1000)
    conds = {name: cond_of(capsys, pose) for name, pose in (("good", GOOD), ("poor", POOR))}
    assert conds["poor"] > 10 * conds["good"]
    images = {
        name: screenshot(show_html(tmp_path, pose, name), tmp_path / f"{name}.png")
        for name, pose in (("good", GOOD), ("poor", POOR))
    }
    capsys.readouterr()
    for name, img in images.items():
        assert img.std() > 10, f"{name}: blank screenshot"
        other = "poor" if name == "good" else "good"
        own_pixels = count_color(img, scale.rgb(conds[name]))
        assert own_pixels > 500, f"{name}: platform colour not found"
        assert count_color(img, scale.rgb(conds[other])) < own_pixels / 20
    assert scale.rgb(conds["good"]) != scale.rgb(conds["poor"])


@needs_chromium
def test_browser_plays_the_sweep_animation_with_per_pose_colours(tmp_path):
    out, html = tmp_path / "sweep", tmp_path / "anim.html"
    assert (
        main(
            [
                "sweep",
                "--engine",
                "analytic",
                "--rx",
                "-40deg:40deg:9",
                "--ry",
                "-40deg:40deg:9",
                "--z",
                "150mm",
                "--units",
                "m",
                "--out",
                str(out),
                "--no-progress",
                "--meshcat",
                "--html",
                str(html),
            ]
        )
        == 0
    )
    img = screenshot(html, tmp_path / "anim.png")
    assert img.std() > 10
    probe = """<script>setTimeout(() => { const out = [];
      for (const frame of [0, 20, 40, 60]) { viewer.animator.pause(); viewer.animator.seek(frame / 10);
        const obj = viewer.scene_tree.find(["meshcat", "pm_dhj", "platform_indicator", "<object>"]).object;
        let hex = "none"; obj.traverse(o => { if (o.material) hex = o.material.color.getHexString(); });
        out.push(hex); }
      viewer.animator.seek(2.0);
      setTimeout(() => { document.title = "PROBE " + out.join(" ") + " VALUE "
        + document.getElementById("pm-frame-value").textContent; }, 400); }, 1000);</script></body>"""
    probed = tmp_path / "probe.html"
    probed.write_text(html.read_text().replace("</body>", probe))
    dom = dump_dom(probed)
    seen = re.search(r"PROBE ([0-9a-f ]+) VALUE", dom).group(1).split()
    shown_value = float(re.search(r"VALUE ([0-9.e+]+)<", dom).group(1))
    import json

    import pm_dhj
    from pm_dhj.viz.scenes import sweep_frames as _sweep_frames

    result = pm_dhj.sweep(
        grid=pm_dhj.Grid(
            z=np.array([0.15]),
            rx=np.radians(np.linspace(-40, 40, 9)),
            ry=np.radians(np.linspace(-40, 40, 9)),
        ),
        units=("m",),
        engine="analytic",
        progress=False,
    )
    indices, _ = _sweep_frames(result, 300)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["per_unit"]["m"]["n_poses"] == 81
    legend_low, legend_high = (
        float(v)
        for v in re.search(
            r"<span>([\d.e+]+)</span>\s*<span>log scale</span><span>"
            r"([\d.e+]+)</span>",
            html.read_text(),
        ).groups()
    )
    scale = ColorScale(legend_low, legend_high)
    for frame, hexcolor in zip([0, 20, 40, 60], seen):
        cond = result.data["m"]["cond_Jdh"][indices[frame]]
        expected = np.array(scale.rgb(cond, str(result.data["m"]["status"][indices[frame]])))
        got = np.array([int(hexcolor[k : k + 2], 16) for k in (0, 2, 4)]) / 255
        assert np.abs(got - expected).max() <= 1.5 / 255, (frame, hexcolor, expected)
    assert len(set(seen)) > 1
    # the legend follows the animation: frame 20 (t = 2 s at 10 fps) shows that pose's cond(J_dh)
    assert shown_value == pytest.approx(result.data["m"]["cond_Jdh"][indices[20]], rel=1e-3)


def _listening_addresses(port):
    """Local addresses (hex, from /proc/net/tcp*) listening on ``port``."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as fh:
            for line in fh.readlines()[1:]:
                fields = line.split()
                addr, state = fields[1], fields[3]
                if state == "0A" and int(addr.split(":")[1], 16) == port:
                    found.append(addr.split(":")[0])
    return found


def _start_show(*extra):
    proc = subprocess.Popen(
        [sys.executable, "-m", "pm_dhj.cli", "show", "--pose", GOOD, *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    url = pid = None
    deadline = time.time() + 60
    while time.time() < deadline and (url is None or pid is None):
        line = proc.stdout.readline()
        if not line:
            break
        if "meshcat viewer" in line:
            url = line.split(": ", 1)[1].strip()
        if line.startswith("meshcat server pid"):
            pid = int(line.split()[3].rstrip(";"))
    assert url and pid, proc.stderr.read() if proc.poll() is not None else "no URL printed"
    return proc, url, pid


def _gone(pid, timeout=10):
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        try:
            os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:
            pass
        time.sleep(0.1)
    return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_live_viewer_is_loopback_only_and_leaves_no_orphan(sig):
    proc, url, pid = _start_show()
    try:
        port = int(re.search(r":(\d+)/", url).group(1))
        assert url.startswith("http://127.0.0.1:")
        page = urllib.request.urlopen(url, timeout=10).read().decode()
        assert "pm-legend" in page and "cond(J_dh)" in page
        addresses = _listening_addresses(port)
        assert addresses and all(a == "0100007F" for a in addresses), addresses
        proc.send_signal(sig)
        proc.wait(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _gone(pid), "meshcat server survived its parent"


def test_server_exits_when_its_parent_is_killed_and_takes_its_page():
    proc, _, pid = _start_show()
    pages = list(Path(tempfile.gettempdir()).glob(f"{viz_server.PAGE_PREFIX}{proc.pid}-*.html"))
    assert len(pages) == 1
    proc.kill()
    proc.wait()
    assert _gone(pid, timeout=10)
    assert not pages[0].exists(), "SIGKILL of show left its page behind"


def test_stale_pages_of_dead_processes_are_removed():
    stale = Path(tempfile.gettempdir()) / f"{viz_server.PAGE_PREFIX}999999999-x.html"
    stale.write_text("old")
    viz_server.remove_stale_pages()
    assert not stale.exists()


def test_busy_port_is_skipped():
    busy = socket.socket()
    busy.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        busy.bind(("127.0.0.1", 7000))
        busy.listen()
    except OSError:
        pass  # 7000 is taken already: the server must skip it all the same
    try:
        with viz_server.LocalMeshcatServer(legend="") as server:
            assert ":7000/" not in server.web_url
            assert urllib.request.urlopen(server.web_url, timeout=10).status == 200
            pid = server.process.pid
        assert _gone(pid)
    finally:
        busy.close()


def test_missing_server_times_out_with_a_typed_error(monkeypatch):
    monkeypatch.setattr(viz_server, "ZMQ_TIMEOUT_MS", 300)
    with pytest.raises(ViewerError):
        window = viz_server._TimeoutWindow.__new__(viz_server._TimeoutWindow)
        window.zmq_url = "tcp://127.0.0.1:1"  # nothing listens there
        window.connect_zmq()
        window.send(meshcat.commands.Delete(meshcat.path.Path(("meshcat",))))


def test_get_image_is_refused():
    window = viz_server._TimeoutWindow.__new__(viz_server._TimeoutWindow)
    with pytest.raises(ViewerError, match="block forever"):
        window.get_image()


def test_each_live_viewer_gets_its_own_random_port_and_command_socket():
    with viz_server.LocalMeshcatServer(legend="") as a, viz_server.LocalMeshcatServer(legend="") as b:
        ports = {url.rsplit(":", 1)[1].split("/")[0] for url in (a.web_url, b.web_url)}
        assert len(ports) == 2 and not ports & {"6000", "7000"}
        assert all(url.startswith("http://127.0.0.1:") for url in (a.web_url, b.web_url))
        assert a.zmq_url != b.zmq_url  # private unix sockets (tests/viz/test_live_server_...)
        assert all(url.startswith("ipc://") for url in (a.zmq_url, b.zmq_url))
