"""eco_mpc.viz end to end: a real short run, a real loopback meshcat server, real headless Chromium.

Robot pixels are found by colour: the thighs and forearms are orange, which neither the sky nor the floor
has; the push arrow is magenta. Skipped only where no Chromium is installed (CI installs Debian's).
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from eco_mpc.cli import main
from eco_mpc.viz.screenshot import find_chromium

needs_chromium = pytest.mark.skipif(find_chromium() is None,
                                    reason="no Chromium installed (apt-get install chromium)")


def colour_counts(png):
    from PIL import Image

    a = np.asarray(Image.open(png).convert("RGB")).astype(int)
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    orange = (r > 140) & (g > 50) & (g < 170) & (b < 90) & (r - g > 50)
    magenta = (r > 120) & (b > 120) & (g < 90)
    return int(orange.sum()), int(magenta.sum())


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from eco_mpc.registry import make_controller
    from eco_mpc.runner import run_controller
    from eco_mpc.simulator import Push

    # a sideways push (+y) faces the default camera, which looks from the front right
    result = run_controller(make_controller("stand"), 0.5, pushes=[Push(0.2, 0.15, (0.0, 20.0, 0.0))])
    out = tmp_path_factory.mktemp("viz") / "stand_push"
    result.save(out)
    return out


def _listening(port):
    """Local addresses (hex ip) listening on ``port`` in /proc/net/tcp (IPv4) and tcp6."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        with open(table) as f:
            next(f)
            for line in f:
                local, state = line.split()[1], line.split()[3]
                ip, p = local.split(":")
                if state == "0A" and int(p, 16) == port:
                    found.append(ip)
    return found


def test_server_binds_loopback_only_and_stops():
    from eco_mpc.viz.server import MeshcatServer

    with MeshcatServer() as srv:
        web_port = int(srv.web_url.rsplit(":", 1)[1].split("/")[0])
        zmq_port = int(srv.zmq_url.rsplit(":", 1)[1])
        for port in (web_port, zmq_port):
            addrs = _listening(port)
            assert addrs, f"nothing listens on {port}"
            assert set(addrs) == {"0100007F"}, f"port {port} bound to {addrs}, not 127.0.0.1 only"
        proc = srv.proc
    assert proc.poll() is not None
    assert not _listening(web_port)


def test_server_ends_when_its_owner_is_killed(tmp_path):
    script = textwrap.dedent("""
        import sys, time
        from eco_mpc.viz.server import MeshcatServer
        s = MeshcatServer().start()
        print(s.proc.pid, flush=True)
        time.sleep(60)
    """)
    owner = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    child = int(owner.stdout.readline())
    owner.send_signal(signal.SIGKILL)  # no atexit, no cleanup: the child must notice by itself
    owner.wait()
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            break
        # a zombie has exited too: its parent (init or a subreaper) reaps it
        with open(f"/proc/{child}/stat") as f:
            if f.read().split(")")[-1].split()[0] == "Z":
                break
        time.sleep(0.1)
    else:
        os.kill(child, signal.SIGKILL)
        pytest.fail("the meshcat server outlived its owner by 5 s")


@needs_chromium
def test_replay_renders_robot_frames_differ_and_animation_plays(run_dir, tmp_path):
    from eco_mpc.viz.replay import ReplayPainter
    from eco_mpc.viz.runs import load_run
    from eco_mpc.viz.scene import RobotScene
    from eco_mpc.viz.screenshot import screenshot
    from eco_mpc.viz.server import MeshcatServer
    from eco_mpc.viz.track import build_track

    run = load_run(run_dir)
    scene = RobotScene()
    track = build_track(run, scene)
    assert len(track) == int(np.floor((track.times[-1] - track.times[0]) * 30 + 1e-9)) + 1
    assert len(track.actual) == 2  # both feet down from the start, no step taken
    with MeshcatServer() as srv:
        vis = srv.visualizer()
        empty = screenshot(srv.web_url, tmp_path / "empty.png")
        painter = ReplayPainter(vis, scene)
        painter.draw(track, run.label)
        painter.show_time(track, 0.1)
        before = screenshot(srv.web_url, tmp_path / "t0.1.png")
        painter.show_time(track, 0.3)
        during = screenshot(srv.web_url, tmp_path / "t0.3.png")
        # the animation of a push-free window, played by the browser, must take the push arrow away
        painter.play(build_track(run, scene, start_s=0.4, end_s=0.5))
        played = screenshot(srv.web_url, tmp_path / "played.png", settle_ms=3000)
    orange_empty, magenta_empty = colour_counts(empty)
    orange_before, magenta_before = colour_counts(before)
    orange_during, magenta_during = colour_counts(during)
    _, magenta_played = colour_counts(played)
    assert orange_empty < 50 and magenta_empty < 20
    assert orange_before > 500 and orange_during > 500, "the robot's orange links are not in the picture"
    assert magenta_before < 20, "a push arrow is drawn before the push"
    assert magenta_during > 60, "no push arrow while the push acts"
    assert magenta_played < 20, "the animation did not move the scene to its push-free frames"
    a = np.asarray(__import__("PIL.Image").Image.open(before).convert("RGB")).astype(int)
    b = np.asarray(__import__("PIL.Image").Image.open(during).convert("RGB")).astype(int)
    assert (np.abs(a - b).sum(-1) > 30).sum() > 100, "two replay times give the same picture"


@needs_chromium
def test_view_command_screenshot(run_dir, tmp_path, capsys):
    png = tmp_path / "shot.png"
    rc = main(["view", str(run_dir), "--screenshot", str(png), "--start", "0.3", "--size", "640x480"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "stand_push" in out and "push 20 N at 90 deg" in out and "stood" in out
    from PIL import Image

    assert Image.open(png).size == (640, 480)
    orange, magenta = colour_counts(png)
    assert orange > 300 and magenta > 40


def test_view_command_argument_errors(tmp_path, capsys):
    assert main(["view", str(tmp_path / "missing")]) == 2
    assert "run directory not found" in capsys.readouterr().err
    assert main(["view", str(tmp_path)]) == 2
    assert "neither trajectory.npz" in capsys.readouterr().err
    assert main(["view", str(tmp_path), "--start", "2", "--end", "1"]) == 2
    assert "before --start" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["view"])  # RUN_DIR is required


def test_view_on_a_busy_port_is_a_clear_error(run_dir, tmp_path, capsys):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        if port < 1024:
            pytest.skip("the OS gave a privileged port")
        rc = main(["view", str(run_dir), "--port", str(port), "--screenshot", str(tmp_path / "x.png")])
    assert rc == 2
    assert f"port {port} on 127.0.0.1 is in use" in capsys.readouterr().err


def test_view_bad_speed_and_start_beyond_record(run_dir, capsys):
    assert main(["view", str(run_dir), "--speed", "0", "--screenshot", "x.png"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["view", str(run_dir), "--start", "9", "--screenshot", "x.png"]) == 2
    assert "after the end of the record" in capsys.readouterr().err


def test_live_viewer_throttles_and_closes(run_dir):
    from eco_mpc.state import GroundTruth
    from eco_mpc.viz import LiveViewer
    from eco_mpc.simulator import Push

    traj = np.load(run_dir / "trajectory.npz")
    viewer = LiveViewer(fps=30, pushes=[Push(0.2, 0.15, (0.0, 20.0, 0.0))], quiet=True, realtime=False)
    proc = viewer.server.proc

    def state(i):
        return GroundTruth(t=float(traj["t"][i]), q=traj["q"][i], qdot=traj["qdot"][i],
                          base_pos=traj["base_pos"][i], base_quat=traj["base_quat"][i],
                          base_lin_vel=traj["base_lin_vel"][i], base_ang_vel=traj["base_ang_vel"][i],
                          contact=traj["contact"][i], contact_force=traj["contact_force"][i], tau=traj["tau"][i])

    states = [state(i) for i in range(len(traj["t"]))]
    queued, calls = 0, 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 1.0:
        queued += viewer.on_step(states[calls % len(states)])
        calls += 1
    wall = time.perf_counter() - t0
    viewer.close()
    assert calls > 10 * queued, "on_step is not throttled"
    assert 1 <= queued <= wall * 30 + 1
    assert 1 <= viewer.frames_drawn <= queued
    assert proc.poll() is not None, "the server still runs after close()"
    assert viewer.on_step(states[0]) is False  # closed viewers ignore further states
    viewer.close()  # a second close is harmless


def _server_children():
    """Pids of this process's children that run the meshcat server."""
    out = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read()
        except (OSError, IndexError, ValueError):
            continue
        if ppid == os.getpid() and b"eco_mpc.viz.server" in cmd:
            out.append(int(pid))
    return out


def test_walk_with_viz_runs_at_real_time_and_stops_its_server(capsys):
    t0 = time.perf_counter()
    rc = main(["walk", "--controller", "stand", "--speed", "0", "--duration", "0.4", "--viz"])
    wall = time.perf_counter() - t0
    out = capsys.readouterr().out
    assert rc == 0
    assert "live view at http://127.0.0.1:" in out
    assert wall >= 0.38, "the live view did not hold the run to real time"
    assert not _server_children(), "the live viewer's server outlived the run"


def _watch_websocket(url, timeout_s=60.0):
    """Connect to the viewer's websocket like a browser does; return the command types received."""
    import asyncio

    import umsgpack
    from tornado.websocket import websocket_connect

    ws_url = url.replace("http://", "ws://").split("/static")[0] + "/"

    async def watch():
        ws = await websocket_connect(ws_url)
        kinds = []
        while True:
            msg = await asyncio.wait_for(ws.read_message(), timeout_s)
            if msg is None:  # the server went away
                return kinds
            kinds.append(umsgpack.unpackb(msg)["type"])

    return asyncio.run(watch())


def test_view_sweep_interactive_plays_cases_in_order_once_a_browser_connects(run_dir, tmp_path):
    import shutil

    sweep = tmp_path / "sweep"
    shutil.copytree(run_dir, sweep / "b_second")
    shutil.copytree(run_dir, sweep / "a_first")
    p = subprocess.Popen([sys.executable, "-u", "-m", "eco_mpc.cli", "view", str(sweep), "--speed", "4",
                          "--hold", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = p.stdout.readline()
        assert "waiting for a browser" in first, first + p.stderr.read()
        url = first.split("open ", 1)[1].split()[0]
        assert url.startswith("http://127.0.0.1:")
        kinds = _watch_websocket(url)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 0, err
    assert kinds.count("set_animation") == 2, "each case is sent as one meshcat animation"
    assert kinds.count("set_object") > 40
    lines = [ln for ln in out.splitlines() if "] " in ln]
    assert lines[0].startswith("eco-mpc view: [1/2] a_first | push 20 N at 90 deg")
    assert lines[1].startswith("eco-mpc view: [2/2] b_second")
    assert "at x4" in lines[0]


# ---- a gait file replayed (eco-mpc gait show --viz / --screenshot) ------------------------------
GAIT_FILE = "planners/gait/library/bruce_gait_v0.100.json"


def test_gait_run_holds_the_gaits_steps():
    from eco_mpc.viz.gait_replay import gait_run
    from planners.gait import Gait
    from pathlib import Path

    gait = Gait.load(Path(__file__).resolve().parents[2] / GAIT_FILE)
    run = gait_run(gait, steps=2, rate_hz=100.0)
    tr = run.trajectory
    assert tr["t"][-1] == pytest.approx(np.floor(2 * gait.step_time * 100) / 100)
    np.testing.assert_allclose(tr["q"][0, :10], gait.nodes["x"][0, 6:16], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(tr["base_quat"], axis=1), 1.0, atol=1e-12)
    # it walks forward one step length per step, and a foot is always down
    k = int(round(gait.step_time * 100))
    assert tr["base_pos"][k, 0] - tr["base_pos"][0, 0] == pytest.approx(gait.step_length, abs=2e-3)
    assert tr["contact"].any(axis=1).all()
    with pytest.raises(ValueError, match="steps"):
        gait_run(gait, steps=0)


@needs_chromium
def test_gait_show_screenshot_draws_the_robot_and_its_server_stops(tmp_path, capsys):
    from pathlib import Path

    gait = Path(__file__).resolve().parents[2] / GAIT_FILE
    import socket

    with socket.socket() as sock:   # a free port for the replay's server
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    png = tmp_path / "gait.png"
    rc = main(["gait", "show", str(gait), "--out", str(tmp_path / "plot.png"), "--no-check",
               "--screenshot", str(png), "--port", str(port)])
    assert rc == 0, capsys.readouterr().err
    assert png.is_file() and (tmp_path / "plot.png").is_file()
    orange, _ = colour_counts(png)
    assert orange > 300  # the robot's thighs and forearms are in the picture
    # the command has returned and its server with it: nothing listens on its port any more
    assert not _listening(port)
    assert f"wrote {png}" in capsys.readouterr().out


def test_gait_show_replay_argument_errors(tmp_path, capsys):
    from pathlib import Path

    gait = Path(__file__).resolve().parents[2] / GAIT_FILE
    assert main(["gait", "show", str(gait), "--out", str(tmp_path / "p.png"), "--no-check", "--viz",
                 "--steps", "0"]) == 2
    assert "--steps" in capsys.readouterr().err
    assert main(["gait", "show", str(gait), "--out", str(tmp_path / "p.png"), "--no-check", "--viz",
                 "--hold", "-1"]) == 2
    assert "--hold" in capsys.readouterr().err
