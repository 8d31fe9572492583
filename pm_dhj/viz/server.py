"""Views stage, server: pm_dhj's Meshcat server on loopback only, and its handling as a child.

meshcat's own ``meshcat-server`` binds its HTTP port on every interface and its ZeroMQ command
socket on a TCP port any local process can reach; this one wraps the same bridge
(``meshcat.servers.zmqserver.ZMQWebSocketBridge``) with an application whose ``listen`` is
pinned to loopback and that answers only requests whose ``Host`` is a loopback name with its
own port (403 otherwise: a page on a DNS-rebound name cannot read the scene), takes its
commands on an ``ipc://`` socket in a private (0700) folder of its own, serves pm_dhj's page
(viewer + legend overlay, :mod:`pm_dhj.viz.page`) at ``/pm_dhj.html``, and exits when the
process that started it is gone.

The server runs as a child process (``python -m pm_dhj.viz.server``, :func:`main`), started
and ended by :class:`LocalMeshcatServer`: killed with its parent (SIGTERM, Ctrl-C, or the
parent dying). Nothing here calls meshcat's ``get_image`` (it blocks forever without a
browser).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import ipaddress
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Optional, Union

import meshcat
import tornado.web
import zmq
from meshcat.servers import zmqserver
from tornado.httpserver import HTTPServer
from zmq.eventloop.zmqstream import ZMQStream

from pm_dhj.core.errors import PmDhjError
from pm_dhj.core.processes import pid_alive, watch_parent
from pm_dhj.viz.page import MeshcatCommand, page_html

SERVER_START_TIMEOUT_S = 20.0
ZMQ_TIMEOUT_MS = 5000


class ViewerError(PmDhjError):
    """The Meshcat viewer could not be started or reached."""


class LoopbackApplication(tornado.web.Application):
    """A tornado application that can only listen on 127.0.0.1."""

    def listen(  # type: ignore[override]  # binds to loopback by default
        self, port: int, address: str = "127.0.0.1", **kwargs: Any
    ) -> HTTPServer:
        """Listen on ``port`` of 127.0.0.1, whatever ``address`` says (``kwargs``: tornado's
        own keyword arguments, passed on)."""
        return super().listen(port, address="127.0.0.1", **kwargs)


ZMQ_DIR_PREFIX = "pm_dhj-zmq-"
"""Private folders of the command sockets: ``pm_dhj-zmq-<parent pid>-*`` in the temp folder."""
ZMQ_SOCKET = "zmq"
"""The command socket's name inside its folder."""


def loopback_host(host: Optional[str], port: int) -> bool:
    """Whether an HTTP ``Host`` header names this server on loopback: ``localhost``, an address
    of 127.0.0.0/8 or ``[::1]``, with the server's ``port``.

    >>> loopback_host("127.0.0.1:7001", 7001), loopback_host("localhost:7001", 7001)
    (True, True)
    >>> loopback_host("rebind.attacker.example:7001", 7001), loopback_host("127.0.0.1", 7001)
    (False, False)
    """
    name, sep, rest = (host or "").strip().rpartition(":")
    if not sep or rest != str(port):
        return False
    if name.startswith("[") and name.endswith("]"):
        name = name[1:-1]
        try:
            return ipaddress.IPv6Address(name) == ipaddress.IPv6Address("::1")
        except ValueError:
            return False
    if name.lower() == "localhost":
        return True
    try:
        return ipaddress.IPv4Address(name) in ipaddress.IPv4Network("127.0.0.0/8")
    except ValueError:
        return False


class LoopbackOnly(tornado.web.RequestHandler):
    """Refuses (403) a request whose ``Host`` is not this server's loopback name and port, so
    that a page served from a rebound DNS name cannot read the scene or open the websocket."""

    def prepare(self) -> None:
        if not loopback_host(self.request.host, self.application.settings["loopback_port"]):
            raise tornado.web.HTTPError(403, "Host %r is not this server", self.request.host)


class RefusedHandler(LoopbackOnly):
    """Any other path: 403 for a foreign Host, else 404."""

    def prepare(self) -> None:
        super().prepare()
        raise tornado.web.HTTPError(404)


class StaticHandler(LoopbackOnly, zmqserver.StaticFileHandlerNoCache):
    pass


class WebSocketHandler(LoopbackOnly, zmqserver.WebSocketHandler):
    def on_message(self, message: Union[str, bytes]) -> None:
        """Ignored: meshcat's handler forwards a page's message (a captured image) onto the
        command socket, which pm_dhj never asks for (it never calls ``get_image``); a page
        must not be able to write there."""


class PageHandler(LoopbackOnly):
    def initialize(self, page_file: str) -> None:
        self.page_file = page_file

    def get(self) -> None:
        self.set_header("Cache-Control", "no-store")
        self.set_header("Content-Type", "text/html; charset=utf-8")
        with open(self.page_file, encoding="utf-8") as fh:
            self.write(fh.read())


class LoopbackBridge(zmqserver.ZMQWebSocketBridge):
    page_file = None

    def __init__(self, zmq_url: str, host: str, port: int) -> None:
        self.http_port = port  # make_app, called by the bridge's __init__, needs it
        super().__init__(zmq_url=zmq_url, host=host, port=port)

    def make_app(self) -> tornado.web.Application:
        return LoopbackApplication(
            [
                (
                    r"/static/(.*)",
                    StaticHandler,
                    {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML},
                ),
                (r"/pm_dhj.html", PageHandler, {"page_file": self.page_file}),
                (r"/", WebSocketHandler, {"bridge": self}),
            ],
            default_handler_class=RefusedHandler,
            loopback_port=self.http_port,
        )

    def setup_zmq(self, url: str) -> tuple[zmq.Socket, ZMQStream, str]:
        out = super().setup_zmq(url)
        if url.startswith("ipc://"):  # the folder is 0700 already; the socket too, to be sure
            os.chmod(url[len("ipc://") :], 0o600)
        return out


def private_zmq_url(parent_pid: int) -> str:
    """``ipc://<folder>/zmq`` in a new folder only this user can enter (``tempfile.mkdtemp``:
    mode 0700, random name), so that no other user's process can send the viewer commands."""
    folder = tempfile.mkdtemp(prefix=f"{ZMQ_DIR_PREFIX}{parent_pid}-")
    path = os.path.join(folder, ZMQ_SOCKET)
    if len(path.encode()) > 100:  # sun_path holds 107 bytes
        os.rmdir(folder)
        folder = tempfile.mkdtemp(prefix=f"{ZMQ_DIR_PREFIX}{parent_pid}-", dir="/tmp")
        path = os.path.join(folder, ZMQ_SOCKET)
    return f"ipc://{path}"


def remove_zmq_socket(zmq_url: Optional[str]) -> None:
    """Remove the command socket of ``zmq_url`` and its private folder (nothing else: a folder
    holding anything but that socket is left alone)."""
    if not zmq_url or not zmq_url.startswith("ipc://"):
        return
    path = Path(zmq_url[len("ipc://") :])
    folder = path.parent
    if not folder.name.startswith(ZMQ_DIR_PREFIX) or folder.is_symlink():
        return
    try:
        if path.is_socket():
            path.unlink()
        folder.rmdir()  # fails (and is left) if anything else is in it
    except OSError:
        pass


def _free_port():
    """A TCP port on 127.0.0.1 that the OS has just found free (random, per run)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--page", required=True, help="HTML file served at /pm_dhj.html")
    parser.add_argument("--parent-pid", type=int, required=True)
    parser.add_argument("--http-port", type=int, default=None)
    args = parser.parse_args(argv)
    LoopbackBridge.page_file = args.page
    # a per-run port picked by the OS instead of meshcat's fixed 7000 upward, so that another
    # local process cannot find the viewer at a well-known address; the commands come on a
    # unix socket in a private folder instead of meshcat's TCP port 6000 upward, which any
    # local process could reach
    http_port = _free_port() if args.http_port is None else args.http_port
    if zmq.has("ipc"):
        zmq_url = private_zmq_url(args.parent_pid)
    else:  # no unix sockets (Windows): loopback TCP, open to local processes (docs/meshcat)
        zmq_url = f"tcp://127.0.0.1:{_free_port()}"
    try:
        bridge = LoopbackBridge(zmq_url=zmq_url, host="127.0.0.1", port=http_port)
    except BaseException:
        remove_zmq_socket(zmq_url)
        raise
    page_url = bridge.web_url.replace("/static/", "/pm_dhj.html")
    bridge.web_url = page_url
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={page_url}", flush=True)
    # the loop is stopped from the watcher thread through the loop's own thread-safe callback
    watch_parent(args.parent_pid, lambda: bridge.ioloop.add_callback(bridge.ioloop.stop))
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    finally:
        # the page and socket are this server's: they go with it, even when the parent was
        # SIGKILLed
        Path(args.page).unlink(missing_ok=True)
        bridge.zmq_socket.close(linger=0)
        remove_zmq_socket(zmq_url)
    return 0


class _TimeoutWindow(meshcat.visualizer.ViewerWindow):
    """meshcat's window with bounded zmq waits: a dead server raises instead of hanging."""

    def connect_zmq(self) -> None:
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, ZMQ_TIMEOUT_MS)
        self.zmq_socket.setsockopt(zmq.SNDTIMEO, ZMQ_TIMEOUT_MS)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.connect(self.zmq_url)

    def send(self, command: MeshcatCommand) -> None:
        try:
            super().send(command)
        except zmq.error.Again:
            raise ViewerError(
                f"meshcat server at {self.zmq_url} did not answer within "
                f"{ZMQ_TIMEOUT_MS / 1000:g} s"
            ) from None

    def get_image(self) -> None:
        raise ViewerError(
            "get_image needs a browser attached and can block forever; pm_dhj never uses it"
        )


PAGE_PREFIX = "pm_dhj-page-"
"""Temporary pages of the live server: ``pm_dhj-page-<pid>-*.html`` in the temp folder."""


def remove_stale_pages() -> None:
    """Remove live-server pages and command-socket folders left by processes that are gone
    (their server removes them when it exits; this catches a server that was killed with its
    parent)."""
    for page in Path(tempfile.gettempdir()).glob(f"{PAGE_PREFIX}*.html"):
        pid = page.name[len(PAGE_PREFIX) :].split("-", 1)[0]
        if not (pid.isdigit() and pid_alive(int(pid))):
            page.unlink(missing_ok=True)
    for folder in Path(tempfile.gettempdir()).glob(f"{ZMQ_DIR_PREFIX}*"):
        pid = folder.name[len(ZMQ_DIR_PREFIX) :].split("-", 1)[0]
        if pid.isdigit() and not pid_alive(int(pid)):
            remove_zmq_socket(f"ipc://{folder / 'zmq'}")  # only our socket and its folder


class LocalMeshcatServer:
    """pm_dhj's meshcat server (:func:`main`) as a child process: loopback
    only, killed on exit.

    Use as a context manager; SIGTERM and SIGINT in the parent end the context cleanly.
    """

    def __init__(self, legend: str = "", http_port: Optional[int] = None) -> None:
        remove_stale_pages()
        self._page = tempfile.NamedTemporaryFile(
            "w",
            prefix=f"{PAGE_PREFIX}{os.getpid()}-",
            suffix=".html",
            delete=False,
            encoding="utf-8",
        )
        self._page.write(page_html("", legend, live=True))
        self._page.close()
        self._http_port = http_port
        self._process: Optional[subprocess.Popen[str]] = None
        self.zmq_url: Optional[str] = None
        self.web_url: Optional[str] = None
        self.window: Optional[_TimeoutWindow] = None

    def __enter__(self) -> LocalMeshcatServer:
        args = [
            sys.executable,
            "-u",
            "-m",
            "pm_dhj.viz.server",
            "--page",
            self._page.name,
            "--parent-pid",
            str(os.getpid()),
        ]
        if self._http_port is not None:
            args += ["--http-port", str(self._http_port)]
        self._process = subprocess.Popen(
            args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        try:
            self.zmq_url, self.web_url = self._read_urls()
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its own URL banner
                self.window = _TimeoutWindow(self.zmq_url, start_server=False, server_args=[])
        except BaseException:
            self.close()
            raise
        return self

    @property
    def process(self) -> subprocess.Popen[str]:
        """The server's child process (a :class:`ViewerError` before the context starts it)."""
        if self._process is None:
            raise ViewerError("the meshcat server is not started: use it as a context manager")
        return self._process

    def _read_urls(self) -> tuple[str, str]:
        process, stdout = self.process, self.process.stdout
        assert stdout is not None  # started with stdout=PIPE
        lines: list[str] = []
        done = threading.Event()

        def reader() -> None:
            for line in stdout:
                lines.append(line.strip())
                if line.startswith("web_url="):
                    break
            done.set()

        threading.Thread(target=reader, daemon=True).start()
        if not done.wait(SERVER_START_TIMEOUT_S) or not any(
            ln.startswith("web_url=") for ln in lines
        ):
            err = process.stderr.read() if process.stderr and process.poll() is not None else ""
            raise ViewerError(
                f"meshcat server did not start within {SERVER_START_TIMEOUT_S:g} s "
                f"({(err or 'no output').strip().splitlines()[-1:]})"
            )
        urls = dict(ln.split("=", 1) for ln in lines if "=" in ln)
        return urls["zmq_url"], urls["web_url"]

    def close(self) -> None:
        """End the server (terminate, then kill after 5 s) and remove its page and socket."""
        process = self._process
        if process is not None and process.poll() is None:
            process.terminate()
            try:
                process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        Path(self._page.name).unlink(missing_ok=True)
        if self.window is not None:
            self.window.zmq_socket.close(linger=0)
        remove_zmq_socket(self.zmq_url)  # the server's, were it killed before it could

    def __exit__(self, *exc: object) -> None:
        self.close()


def serve_until_interrupted(server: LocalMeshcatServer, message: str) -> None:
    """Print ``message`` and block until SIGINT or SIGTERM; the server is closed either way."""
    stop = threading.Event()
    previous = {
        sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        print(message, flush=True)
        while not stop.wait(0.5):
            if server.process.poll() is not None:
                raise ViewerError(f"meshcat server exited with code {server.process.returncode}")
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        server.close()


if __name__ == "__main__":
    sys.exit(main())
