"""Views stage, live server: a meshcat-server on 127.0.0.1 only that dies with its parent.

meshcat's own ``meshcat-server`` binds its HTTP port on every interface; this one wraps the
same bridge (``meshcat.servers.zmqserver.ZMQWebSocketBridge``) with an application whose
``listen`` is pinned to loopback, serves pm_dhj's page (viewer + legend overlay) at
``/pm_dhj.html``, and exits when the process that started it is gone.

Run by :class:`pm_dhj.viz.viewer.LocalMeshcatServer`; not meant to be started by hand.
"""

from __future__ import annotations

import argparse
import socket
import sys
from pathlib import Path
from typing import Any

import tornado.web
from meshcat.servers import zmqserver

from ..processes import watch_parent


class LoopbackApplication(tornado.web.Application):
    """A tornado application that can only listen on 127.0.0.1."""

    def listen(  # type: ignore[override]  # binds to loopback by default
        self, port: Any, address: str = "127.0.0.1", **kwargs: Any
    ) -> Any:
        return super().listen(port, address="127.0.0.1", **kwargs)


class PageHandler(tornado.web.RequestHandler):
    def initialize(self, page_file: Any) -> None:
        self.page_file = page_file

    def get(self) -> None:
        self.set_header("Cache-Control", "no-store")
        self.set_header("Content-Type", "text/html; charset=utf-8")
        with open(self.page_file, encoding="utf-8") as fh:
            self.write(fh.read())


class LoopbackBridge(zmqserver.ZMQWebSocketBridge):
    page_file = None

    def make_app(self) -> Any:
        return LoopbackApplication(
            [
                (
                    r"/static/(.*)",
                    zmqserver.StaticFileHandlerNoCache,
                    {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML},
                ),
                (r"/pm_dhj.html", PageHandler, {"page_file": self.page_file}),
                (r"/", zmqserver.WebSocketHandler, {"bridge": self}),
            ]
        )


def _free_port():
    """A TCP port on 127.0.0.1 that the OS has just found free (random, per run)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def main(argv: Any = None) -> Any:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--page", required=True, help="HTML file served at /pm_dhj.html")
    parser.add_argument("--parent-pid", type=int, required=True)
    parser.add_argument("--zmq-port", type=int, default=None)
    parser.add_argument("--http-port", type=int, default=None)
    args = parser.parse_args(argv)
    LoopbackBridge.page_file = args.page
    # per-run ports picked by the OS instead of meshcat's fixed 6000/7000 upward, so that
    # another local process cannot find the viewer at a well-known address
    zmq_port = _free_port() if args.zmq_port is None else args.zmq_port
    http_port = _free_port() if args.http_port is None else args.http_port
    bridge = LoopbackBridge(zmq_url=f"tcp://127.0.0.1:{zmq_port}", host="127.0.0.1", port=http_port)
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
        # the page is this server's: it goes with it, even when the parent was SIGKILLed
        Path(args.page).unlink(missing_ok=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
