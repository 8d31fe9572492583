"""Views stage, old path: the loopback Meshcat server, now :mod:`pm_dhj.viz.server`.

Re-exports the names this module had; ``python -m pm_dhj.viz.meshcat_server`` still starts
the server (:func:`pm_dhj.viz.server.main`).
"""

import sys

from pm_dhj.viz.server import (
    ZMQ_DIR_PREFIX,
    ZMQ_SOCKET,
    LoopbackApplication,
    LoopbackBridge,
    LoopbackOnly,
    PageHandler,
    RefusedHandler,
    StaticHandler,
    WebSocketHandler,
    loopback_host,
    main,
    private_zmq_url,
    remove_zmq_socket,
)

__all__ = [
    "ZMQ_DIR_PREFIX",
    "ZMQ_SOCKET",
    "LoopbackApplication",
    "LoopbackBridge",
    "LoopbackOnly",
    "PageHandler",
    "RefusedHandler",
    "StaticHandler",
    "WebSocketHandler",
    "loopback_host",
    "main",
    "private_zmq_url",
    "remove_zmq_socket",
]

if __name__ == "__main__":
    sys.exit(main())
