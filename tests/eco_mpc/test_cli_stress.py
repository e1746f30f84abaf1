"""`walk --commands` and `walk --push`: the schedule and push forms, their errors, and a run with both."""

import json

import pytest

from eco_mpc.cli import main
from eco_mpc.runner import CommandEvent
from eco_mpc.schedules import ScheduleError, parse_push, parse_schedule


def test_short_schedule_forms():
    events = parse_schedule("0:0.1, 6:0.2:0.05:-0.3,12:stop,15:-0.1")
    assert events == [CommandEvent(0.0, 0.1), CommandEvent(6.0, 0.2, 0.05, -0.3), CommandEvent(12.0, stop=True),
                      CommandEvent(15.0, -0.1)]


def test_yaml_schedule(tmp_path):
    path = tmp_path / "walk.yaml"
    path.write_text("- {t: 0, vx: 0.1}\n- {t: 6, vx: 0.2, yaw_rate: 0.1}\n- {t: 12, stop: true}\n- '15:0.1'\n")
    assert parse_schedule(str(path)) == [CommandEvent(0.0, 0.1), CommandEvent(6.0, 0.2, 0.0, 0.1),
                                         CommandEvent(12.0, stop=True), CommandEvent(15.0, 0.1)]
    nested = tmp_path / "nested.yml"
    nested.write_text("commands:\n  - {t: 0, vx: 0.05}\n")
    assert parse_schedule(str(nested)) == [CommandEvent(0.0, 0.05)]


@pytest.mark.parametrize("text, names", [
    ("0:0.1,6:fast", ["'6:fast'", "T:VX"]),
    ("0:0.1,6", ["'6'", "T:VX:VY:YAW"]),
    ("0:0.1:0.2", ["'0:0.1:0.2'", "T:stop"]),
    ("0:0.5", ["'0:0.5'", "vx=0.5", "[-0.3, 0.3]"]),
    ("2:0.1", ["t = 2 s", "t = 0"]),
    ("0:0.1,6:0.2,4:0.1", ["increasing", "4 s follows 6 s"]),
    ("missing.yaml", ["not found", "missing.yaml"]),
])
def test_bad_schedules_name_the_token_and_the_form(text, names):
    with pytest.raises(ScheduleError) as err:
        parse_schedule(text)
    for name in names:
        assert name in str(err.value)


def test_push_forms():
    p = parse_push("t=6,dir=90,impulse=1.0,duration=0.1")
    assert (p.t_s, p.direction_deg, p.force_n, p.duration_s) == (6.0, 90.0, pytest.approx(10.0), 0.1)
    q = parse_push("t=2, force=12")
    assert (q.direction_deg, q.force_n, q.duration_s) == (0.0, 12.0, 0.1)


@pytest.mark.parametrize("text, names", [
    ("t=6,dir=90,impuls=1", ["'impuls=1'", "t=T,dir=DEG"]),
    ("t=6,dir=90", ["exactly one of impulse", "force"]),
    ("t=6,impulse=1,force=3", ["exactly one of impulse"]),
    ("t=6,impulse=x", ["impulse 'x' is not a number"]),
    ("dir=9,impulse=1", ["no time t"]),
    ("t=1,impulse=1,duration=0", ["duration=0"]),
    ("t=1,t=2,impulse=1", ["t is given twice"]),
    ("t=1,impulse=500,duration=0.1", ["5000 N", "impulse = force x duration"]),
])
def test_bad_pushes_name_the_token_and_the_form(text, names):
    with pytest.raises(ScheduleError) as err:
        parse_push(text)
    for name in names:
        assert name in str(err.value)


@pytest.mark.parametrize("argv, names", [
    (["--commands", "0:0.1,x:0.2"], ["--commands", "'x:0.2'"]),
    (["--push", "t=1,dir=left,impulse=1"], ["--push", "dir 'left'"]),
    (["--commands", "0:0.1,3:0.2", "--duration", "2"], ["t = 3 s", "end of the run"]),
    (["--push", "t=5,impulse=1", "--duration", "2"], ["t = 5 s"]),
    (["--commands", "0:0.1", "--vy", "0.05"], ["--commands", "--vy"]),
])
def test_walk_refuses_bad_values_with_exit_2(argv, names, cli_exit):
    rc, err = cli_exit("walk", "--controller", "stand", "--duration", "1", *argv)
    assert rc == 2
    for name in names:
        assert name in err


def test_walk_with_a_schedule_and_a_push(capsys):
    rc = main(["walk", "--controller", "stand", "--commands", "0:0.1,0.2:stop", "--push", "t=0.1,dir=90,impulse=0.5",
               "--push", "t=0.3,dir=180,force=4,duration=0.05", "--duration", "0.4", "--window-start", "0", "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["command"] is None
    assert [e["t_s"] for e in s["commands"]] == [0.0, 0.2] and s["commands"][1]["stop"] is True
    left, back = s["pushes"]
    assert left["start_s"] == pytest.approx(0.1, abs=1.5e-3) and left["duration_s"] == 0.1
    assert left["force"][1] == pytest.approx(5.0, abs=0.05) and abs(left["force"][0]) < 0.1
    assert back["force"][0] == pytest.approx(-4.0, abs=0.05)
