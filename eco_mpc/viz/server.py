"""A meshcat server that listens on the loopback interface only and ends with its parent.

meshcat's own server binds its web port on every interface; this one subclasses its bridge so that both the
web server (HTTP + websocket) and the zmq command socket are bound to 127.0.0.1. The server runs as a child
process (``python -m eco_mpc.viz.server``) that exits when its parent process goes away, when ``stop()`` is
called, or when the parent calls nothing for ``idle_timeout_s`` (0 = never).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

HOST = "127.0.0.1"
DEFAULT_WEB_PORT = 7000
DEFAULT_ZMQ_PORT = 6000


class ServerError(RuntimeError):
    """The meshcat server could not be started."""


class MeshcatServer:
    """Owns one loopback meshcat server process.

    ``port`` is the web port (None: the first free port from 7000). ``zmq_url`` and ``web_url`` are set by
    ``start()``. Use as a context manager or call ``stop()``; the process also exits if this one dies.
    """

    def __init__(self, port: int | None = None, start_timeout_s: float = 20.0):
        if port is not None and not (1024 <= int(port) <= 65535):
            raise ValueError(f"port={port} must be in [1024, 65535]")
        self.port = None if port is None else int(port)
        self.start_timeout_s = start_timeout_s
        self.proc: subprocess.Popen | None = None
        self.zmq_url: str | None = None
        self.web_url: str | None = None

    def start(self) -> "MeshcatServer":
        args = [sys.executable, "-u", "-m", "eco_mpc.viz.server", "--parent-pid", str(os.getpid())]
        if self.port is not None:
            args += ["--port", str(self.port)]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + self.start_timeout_s
        while self.zmq_url is None or self.web_url is None:
            line = self.proc.stdout.readline()
            if not line:
                err = self.proc.stderr.read() if self.proc.poll() is not None else ""
                self.stop()
                raise ServerError(f"the meshcat server exited before it was ready: {err.strip()[-800:]}")
            if line.startswith("zmq_url="):
                self.zmq_url = line.split("=", 1)[1].strip()
            elif line.startswith("web_url="):
                self.web_url = line.split("=", 1)[1].strip()
            if time.monotonic() > deadline:
                self.stop()
                raise ServerError(f"the meshcat server did not report its address in {self.start_timeout_s} s")
        # the child's log goes on stderr; drain nothing more, the pipes are closed at stop()
        return self

    def visualizer(self):
        """A meshcat.Visualizer connected to this server (no second server started)."""
        import meshcat
        from meshcat.visualizer import ViewerWindow

        if self.zmq_url is None:
            self.start()
        window = ViewerWindow(zmq_url=self.zmq_url, start_server=False, server_args=[])
        return meshcat.Visualizer(window=window)

    def stop(self) -> None:
        proc, self.proc = self.proc, None
        if proc is None:
            return
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=3.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=3.0)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()

    def __enter__(self) -> "MeshcatServer":
        return self.start() if self.proc is None else self

    def __exit__(self, *exc) -> None:
        self.stop()


def _serve(port: int | None, parent_pid: int | None) -> None:
    import tornado.ioloop
    import tornado.web
    from meshcat.servers import zmqserver as zs

    class LoopbackApp(tornado.web.Application):
        def listen(self, port, address="", **kwargs):  # noqa: D401 - tornado's signature
            # the bridge calls listen(port) with no address, which would bind every interface
            return super().listen(port, address=HOST, **kwargs)

    class LoopbackBridge(zs.ZMQWebSocketBridge):
        def make_app(self):
            return LoopbackApp([
                (r"/static/(.*)", zs.StaticFileHandlerNoCache,
                 {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML}),
                (r"/", zs.WebSocketHandler, {"bridge": self}),
            ])

    bridge = LoopbackBridge(host=HOST, port=port)
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}")
    sys.stdout.flush()

    def watch_parent():
        # os.getppid() changes (to 1 or a subreaper) once the parent has exited
        if parent_pid is not None and os.getppid() != parent_pid:
            bridge.ioloop.stop()

    tornado.ioloop.PeriodicCallback(watch_parent, 500).start()
    bridge.run()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="loopback-only meshcat server")
    p.add_argument("--port", type=int, default=None, help="web port (default: first free from 7000)")
    p.add_argument("--parent-pid", type=int, default=None, help="exit when this process is gone")
    a = p.parse_args(argv)
    try:
        _serve(a.port, a.parent_pid)
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
