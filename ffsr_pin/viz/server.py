"""The meshcat viewer server, bound to 127.0.0.1 and owned by this process.

The viewer server: meshcat's own ``meshcat.servers.zmqserver`` listens on every interface. Here
:class:`LoopbackServer` runs a subclass of its bridge that binds both the zmq socket and the web server to
127.0.0.1, and owns the subprocess: it is killed when the context manager exits (normally, on Ctrl-C or on
an exception), and the kernel kills it (``PR_SET_PDEATHSIG``) if this process dies without cleaning up.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

from ffsr_pin.errors import ViewerError
from ffsr_pin.processes import die_with_parent

with warnings.catch_warnings():  # zmq's DeprecationWarning on import
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import zmq
    from meshcat.visualizer import ViewerWindow

LOOPBACK = "127.0.0.1"
DEFAULT_WEB_PORT = 7000


_BRIDGE_SCRIPT = r"""
import asyncio, errno, os, sys, signal, warnings
warnings.simplefilter("ignore", DeprecationWarning)
signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent owns our lifetime and kills us
parent = int(sys.argv[4])
if os.getppid() != parent:  # the parent died before PR_SET_PDEATHSIG took effect
    sys.exit(1)
asyncio.set_event_loop(asyncio.new_event_loop())
import tornado.httpserver, tornado.ioloop, tornado.netutil, zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge
from meshcat.servers.tree import SceneTree

class LoopbackBridge(ZMQWebSocketBridge):
    '''meshcat's bridge with the zmq socket and the web server bound to one address only.'''

    def __init__(self, host, web_port, zmq_port):
        self.host = host
        self.websocket_pool = set()
        self.app = self.make_app()
        self.ioloop = tornado.ioloop.IOLoop.current()
        self.tree = SceneTree()
        self.zmq_socket, self.zmq_stream, _ = self.setup_zmq("tcp://%s:%s" % (host, zmq_port or "*"))
        self.zmq_url = self.zmq_socket.getsockopt(zmq.LAST_ENDPOINT).decode()
        sockets = tornado.netutil.bind_sockets(web_port, address=host, family=__import__("socket").AF_INET)
        self.http_server = tornado.httpserver.HTTPServer(self.app)
        self.http_server.add_sockets(sockets)
        self.fileserver_port = sockets[0].getsockname()[1]
        self.web_url = "http://%s:%d/static/" % (host, self.fileserver_port)

try:
    bridge = LoopbackBridge(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
except (OSError, zmq.error.ZMQError) as error:
    taken = getattr(error, "errno", None) in (errno.EADDRINUSE, zmq.EADDRINUSE) or "in use" in str(error)
    print("error=%s" % ("port-taken" if taken else "other: %s" % error), flush=True)
    sys.exit(3)
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
bridge.run()
"""


class _LoopbackWindow(ViewerWindow):
    """meshcat's client window on a server we started, with a reply timeout and no print on connect."""

    def __init__(self, zmq_url: str, timeout_s: float) -> None:  # noqa: D107 (ViewerWindow.__init__ prints)
        self.server_proc = None
        self.zmq_url = zmq_url
        self.timeout_ms = int(timeout_s * 1000)
        self.connect_zmq()
        self.web_url = self._request(lambda: self.zmq_socket.send(b"url")).decode()
        self.connect_zmq()  # as meshcat does: a fresh socket after asking for the URL

    def connect_zmq(self) -> None:
        if getattr(self, "zmq_socket", None) is not None:
            self.zmq_socket.close(linger=0)
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, self.timeout_ms)
        self.zmq_socket.connect(self.zmq_url)

    def _request(self, send) -> bytes:
        send()
        try:
            return self.zmq_socket.recv()
        except zmq.Again:
            raise ViewerError(
                f"the meshcat server at {self.zmq_url} did not answer within {self.timeout_ms / 1000:g} s"
            ) from None

    def send(self, command) -> None:
        import umsgpack

        data = command.lower()
        self._request(
            lambda: self.zmq_socket.send_multipart([data["type"].encode(), data["path"].encode(), umsgpack.packb(data)])
        )

    def get_scene(self) -> str:
        return self._request(lambda: self.zmq_socket.send(b"get_scene")).decode("utf-8")

    def close(self) -> None:
        self.zmq_socket.close(linger=0)


class LoopbackServer:
    """meshcat's zmq/web bridge in a subprocess, listening on 127.0.0.1 only; a context manager.

    Args:
        web_port: port of the web viewer; 0 picks a free one. A port already in use is an error.
        zmq_port: port of the zmq socket; 0 picks a free one.
        timeout_s: how long to wait for the server to start or to answer one command [s].

    Inside ``with LoopbackServer() as server:``, ``server.visualizer`` is a connected
    ``meshcat.Visualizer``, ``server.web_url`` the page to open and ``server.pid`` the subprocess.
    """

    def __init__(self, web_port: int = DEFAULT_WEB_PORT, zmq_port: int = 0, timeout_s: float = 120.0) -> None:
        self.web_port = web_port
        self.zmq_port = zmq_port
        self.timeout_s = timeout_s
        self.process: subprocess.Popen | None = None
        self.window: _LoopbackWindow | None = None
        self.visualizer: meshcat.Visualizer | None = None
        self.zmq_url = self.web_url = ""

    @property
    def pid(self) -> int | None:
        return None if self.process is None else self.process.pid

    def start(self) -> LoopbackServer:
        command = [
            sys.executable,
            "-u",
            "-c",
            _BRIDGE_SCRIPT,
            LOOPBACK,
            str(self.web_port),
            str(self.zmq_port),
            str(os.getpid()),
        ]
        self.process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            stdin=subprocess.DEVNULL,
            preexec_fn=die_with_parent,
        )
        try:
            lines = {}
            while "web_url" not in lines:
                line = self.process.stdout.readline().decode().strip()
                if not line:
                    raise ViewerError(f"the meshcat server exited at start (status {self.process.wait()})")
                key, _, value = line.partition("=")
                if key == "error":
                    if value == "port-taken":
                        raise ViewerError(
                            f"port {self.web_port} on {LOOPBACK} is already in use (another viewer?); "
                            "stop it or choose another port",
                            option="port",
                        )
                    raise ViewerError(f"the meshcat server cannot start: {value}")
                lines[key] = value
            self.zmq_url, self.web_url = lines["zmq_url"], lines["web_url"]
            self.window = _LoopbackWindow(self.zmq_url, self.timeout_s)
            self.visualizer = meshcat.Visualizer(window=self.window)
        except BaseException:
            self.stop()
            raise
        return self

    def alive(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def stop(self) -> None:
        """Kill the server subprocess and wait for it (idempotent)."""
        if self.window is not None:
            self.window.close()
            self.window = None
        if self.process is not None:
            if self.process.poll() is None:
                self.process.kill()
            self.process.wait()
            if self.process.stdout is not None:
                self.process.stdout.close()
        self.visualizer = None

    def __enter__(self) -> LoopbackServer:
        return self.start()

    def __exit__(self, *exc_info) -> None:
        self.stop()
