"""Views stage, live server: a meshcat-server on 127.0.0.1 only that dies with its parent.

meshcat's own ``meshcat-server`` binds its HTTP port on every interface and its ZeroMQ command
socket on a TCP port any local process can reach; this one wraps the same bridge
(``meshcat.servers.zmqserver.ZMQWebSocketBridge``) with an application whose ``listen`` is
pinned to loopback and that answers only requests whose ``Host`` is a loopback name with its
own port (403 otherwise: a page on a DNS-rebound name cannot read the scene), takes its
commands on an ``ipc://`` socket in a private (0700) folder of its own, serves pm_dhj's page
(viewer + legend overlay) at ``/pm_dhj.html``, and exits when the process that started it is
gone.

Run by :class:`pm_dhj.viz.viewer.LocalMeshcatServer`; not meant to be started by hand.
"""

from __future__ import annotations

import argparse
import ipaddress
import os
import socket
import sys
import tempfile
from pathlib import Path
from typing import Any, Optional

import tornado.web
import zmq
from meshcat.servers import zmqserver

from pm_dhj.core.processes import watch_parent


class LoopbackApplication(tornado.web.Application):
    """A tornado application that can only listen on 127.0.0.1."""

    def listen(  # type: ignore[override]  # binds to loopback by default
        self, port: Any, address: str = "127.0.0.1", **kwargs: Any
    ) -> Any:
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
    def on_message(self, message: Any) -> None:
        """Ignored: meshcat's handler forwards a page's message (a captured image) onto the
        command socket, which pm_dhj never asks for (it never calls ``get_image``); a page
        must not be able to write there."""


class PageHandler(LoopbackOnly):
    def initialize(self, page_file: Any) -> None:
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

    def make_app(self) -> Any:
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

    def setup_zmq(self, url: str) -> Any:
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


def main(argv: Any = None) -> Any:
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


if __name__ == "__main__":
    sys.exit(main())
