"""Headless Chromium screenshots of a page (the meshcat viewer) for servers without a display.

Chromium runs with a fresh profile directory and with its background networking, component updates, sync
and QUIC off, so it opens no connection but the one to the page.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


class ScreenshotError(RuntimeError):
    """No browser was found or it did not write the picture."""


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable: $ECO_MPC_CHROMIUM, else the first of CANDIDATES on PATH."""
    env = os.environ.get("ECO_MPC_CHROMIUM")
    if env:
        return env if Path(env).is_file() else None
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(url: str, png_path, width: int = 800, height: int = 600, settle_ms: int = 1500,
               timeout_s: float = 15.0, attempts: int = 2) -> Path:
    """Load ``url`` in headless Chromium and write a ``width`` x ``height`` PNG to ``png_path``.

    ``settle_ms`` is the virtual time Chromium gives the page (scene download, first renders) before
    the shot. A Chromium that has not finished after ``timeout_s`` is killed and started again, up to
    ``attempts`` times in all (on a loaded machine one start in many can stall).
    """
    if attempts < 1:
        raise ValueError(f"attempts={attempts} must be >= 1")
    for attempt in range(attempts):
        try:
            return _screenshot_once(url, png_path, width, height, settle_ms, timeout_s)
        except _Stalled:
            if attempt == attempts - 1:
                raise ScreenshotError(f"Chromium did not finish within {timeout_s} s, {attempts} times") from None
    raise AssertionError("unreachable")


class _Stalled(Exception):
    pass


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.communicate()


def _screenshot_once(url, png_path, width, height, settle_ms, timeout_s) -> Path:
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise ValueError(f"screenshot size {width}x{height} must be within 16..4096 pixels per side")
    if not (0 <= settle_ms <= 60000):
        raise ValueError(f"settle_ms={settle_ms} must be in [0, 60000]")
    exe = find_chromium()
    if exe is None:
        raise ScreenshotError("no Chromium found (install the 'chromium' package, or set ECO_MPC_CHROMIUM)")
    out = Path(png_path).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        out.unlink()
    with tempfile.TemporaryDirectory(prefix="eco-mpc-chromium-") as profile:
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--disable-quic", "--no-first-run",
               "--hide-scrollbars", f"--user-data-dir={profile}", f"--window-size={width},{height}",
               f"--virtual-time-budget={settle_ms}", f"--screenshot={out}", url]
        # its own process group, so that a stalled browser goes with all its helper processes
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        try:
            _, err = proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            raise _Stalled() from None
        finally:
            if proc.poll() is None:
                _kill_group(proc)
    if not out.is_file() or out.stat().st_size == 0:
        raise ScreenshotError(f"Chromium wrote no screenshot (exit {proc.returncode}): {err.strip()[-600:]}")
    return out
