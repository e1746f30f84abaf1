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
import tempfile
import time
from pathlib import Path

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
        self._log = None
        self.zmq_url: str | None = None
        self.web_url: str | None = None

    def start(self) -> "MeshcatServer":
        args = [sys.executable, "-u", "-m", "eco_mpc.viz.server", "--parent-pid", str(os.getpid())]
        if self.port is not None:
            args += ["--port", str(self.port)]
        # the server's log goes to a file, not a pipe that nobody reads and that could fill up
        self._log = tempfile.TemporaryFile(mode="w+")
        # the child imports this package even when it is run from a source tree that is not installed
        root = str(Path(__file__).resolve().parents[2])
        env = dict(os.environ)
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self._log, text=True, env=env)
        deadline = time.monotonic() + self.start_timeout_s
        while self.zmq_url is None or self.web_url is None:
            line = self.proc.stdout.readline()
            if not line:
                self.proc.wait(timeout=5.0)
                err = self.log()
                self.stop()
                if self.port is not None and "Address already in use" in err:
                    raise ServerError(f"port {self.port} on {HOST} is in use; pick another with --port")
                raise ServerError(f"the meshcat server exited before it was ready: {err.strip()[-800:]}")
            if line.startswith("zmq_url="):
                self.zmq_url = line.split("=", 1)[1].strip()
            elif line.startswith("web_url="):
                self.web_url = line.split("=", 1)[1].strip()
            if time.monotonic() > deadline:
                self.stop()
                raise ServerError(f"the meshcat server did not report its address in {self.start_timeout_s} s")
        return self

    def log(self) -> str:
        """What the server wrote to its log so far."""
        if self._log is None:
            return ""
        self._log.flush()
        self._log.seek(0)
        return self._log.read()

    def visualizer(self):
        """A meshcat.Visualizer connected to this server (no second server started)."""
        import contextlib
        import io
        import warnings

        with warnings.catch_warnings():
            # meshcat's server module imports a deprecated pyzmq event loop at import time
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
            from meshcat.visualizer import ViewerWindow

        if self.zmq_url is None:
            self.start()
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL; callers print their own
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
        if proc.stdout is not None:
            proc.stdout.close()
        if self._log is not None:
            self._log.close()
            self._log = None

    def __enter__(self) -> "MeshcatServer":
        return self.start() if self.proc is None else self

    def __exit__(self, *exc) -> None:
        self.stop()


def _serve(port: int | None, parent_pid: int | None) -> None:
    import warnings

    import tornado.ioloop
    import tornado.web

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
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
