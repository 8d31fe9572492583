"""The live Meshcat server answers only its own user's loopback clients (adversarial round 4,
items 7 and 23): every HTTP route and the websocket refuse a non-loopback ``Host`` (DNS
rebinding), and the ZeroMQ command socket is a unix socket in a private folder, not a TCP port
any local process can reach."""

import base64
import os
import socket
import stat
import sys
import tempfile
from pathlib import Path

import meshcat
import pytest

from pm_dhj.viz import server as viz_server


@pytest.fixture(scope="module")
def server():
    with viz_server.LocalMeshcatServer(legend="") as live:
        yield live


def _port(server):
    return int(server.web_url.split("//", 1)[1].split("/", 1)[0].rsplit(":", 1)[1])


def _status(port, path, host, extra="Connection: close\r\n"):
    """The status code of a raw HTTP/1.1 GET to 127.0.0.1:port (5 s bound)."""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as conn:
        request = f"GET {path} HTTP/1.1\r\nHost: {host}\r\n{extra}\r\n"
        conn.sendall(request.encode())
        head = b""
        while b"\r\n" not in head:
            chunk = conn.recv(256)
            if not chunk:
                break
            head += chunk
    return int(head.split(b" ", 2)[1])


def _upgrade(port, host, origin=None):
    key = base64.b64encode(os.urandom(16)).decode()
    extra = (
        "Connection: Upgrade\r\n"
        "Upgrade: websocket\r\n"
        "Sec-WebSocket-Version: 13\r\n"
        f"Sec-WebSocket-Key: {key}\r\n"
        + (f"Origin: {origin}\r\n" if origin else "")
    )
    return _status(port, "/", host, extra)


PATHS = ["/pm_dhj.html", "/static/", "/static/main.min.js", "/nowhere"]


def test_loopback_hosts_are_served(server):
    port = _port(server)
    for host in (f"127.0.0.1:{port}", f"localhost:{port}", f"127.8.9.10:{port}"):
        assert [_status(port, p, host) for p in PATHS] == [200, 200, 200, 404], host
    assert _upgrade(port, f"127.0.0.1:{port}", origin=f"http://127.0.0.1:{port}") == 101


@pytest.mark.parametrize(
    "host",
    [
        "rebind.attacker.example:{port}",
        "rebind.attacker.example",
        "localhost.attacker.example:{port}",
        "127.0.0.1.attacker.example:{port}",
        "127.0.0.1:{other}",
        "127.0.0.1",
        "10.0.0.1:{port}",
        "[::2]:{port}",
        "",
    ],
)
def test_a_foreign_host_is_refused_on_every_route_and_the_websocket(server, host):
    port = _port(server)
    host = host.format(port=port, other=port + 1 if port < 65535 else port - 1)
    assert [_status(port, p, host) for p in PATHS] == [403] * len(PATHS)
    origin = f"http://{host}" if host else None  # the rebound page's own origin
    assert _upgrade(port, host, origin=origin) == 403


def test_loopback_host_parser():
    from pm_dhj.viz.server import loopback_host

    assert loopback_host("[::1]:80", 80) and loopback_host("LOCALHOST:7", 7)
    assert not loopback_host("[::1]", 80) and not loopback_host("127.0.0.1:80:80", 80)
    assert not loopback_host("127.1:80", 80) and not loopback_host(None, 80)


def _tcp_listen_ports(pid):
    """TCP ports the process ``pid`` listens on (Linux /proc)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # 0A: LISTEN
                ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_the_command_socket_is_private_and_no_tcp_port(server):
    assert server.zmq_url.startswith("ipc://"), server.zmq_url
    path = Path(server.zmq_url[len("ipc://") :])
    folder = path.parent
    assert folder.name.startswith("pm_dhj-zmq-") and not folder.is_symlink()
    mode = folder.stat()
    assert stat.S_ISDIR(mode.st_mode) and stat.S_IMODE(mode.st_mode) == 0o700
    assert mode.st_uid == os.getuid() and stat.S_ISSOCK(path.stat().st_mode)
    assert sorted(os.listdir(folder)) == ["zmq"]
    # the server listens on its HTTP port only: no ZeroMQ TCP port for other processes
    assert _tcp_listen_ports(server.process.pid) == {_port(server)}
    # and our own client commands it through the socket
    server.window.send(meshcat.commands.Delete(meshcat.path.Path(("meshcat",))))


def test_the_socket_folder_goes_with_the_server():
    with viz_server.LocalMeshcatServer(legend="") as live:
        folder = Path(live.zmq_url[len("ipc://") :]).parent
        assert folder.is_dir()
    assert not folder.exists()


def test_stale_socket_folders_of_dead_processes_are_removed_and_nothing_else():
    base = Path(tempfile.gettempdir())
    stale = Path(tempfile.mkdtemp(prefix="pm_dhj-zmq-999999999-", dir=base))
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(stale / "zmq"))
    sock.close()
    kept = Path(tempfile.mkdtemp(prefix="pm_dhj-zmq-999999998-", dir=base))
    (kept / "notes.txt").write_text("a user's")
    try:
        viz_server.remove_stale_pages()
        assert not stale.exists()
        assert (kept / "notes.txt").read_text() == "a user's"
    finally:
        (kept / "notes.txt").unlink(missing_ok=True)
        kept.rmdir()
        if stale.exists():
            (stale / "zmq").unlink(missing_ok=True)
            stale.rmdir()
