"""Command schedules and single pushes as the command line writes them (``walk --commands``,
``walk --push``), parsed into the runner's :class:`~eco_mpc.runner.CommandEvent` list and a push trigger.

- A schedule: ``"0:0.1,6:0.2,12:stop,15:0.1"``, comma-separated events ``T:VX`` (vx only),
  ``T:VX:VY:YAW`` (all three) or ``T:stop``, with T in s, VX and VY in m/s, YAW in rad/s; or a YAML
  file holding a list of such strings or of mappings ``{t: 6, vx: 0.2, vy: 0.0, yaw_rate: 0.0}`` /
  ``{t: 12, stop: true}`` (a top-level ``commands:`` key may hold the list). The first event is at
  t = 0 and the times increase.
- A push: ``"t=6,dir=90,impulse=1.0,duration=0.1"``: a horizontal force pulse on the pelvis from t (s)
  for ``duration`` (s, default 0.1), ``dir`` in degrees in the robot's heading frame at that time
  (0 forward, 90 left; default 0), and either ``impulse`` (N s) or ``force`` (N).

Each parser raises :class:`ScheduleError` naming the bad token and the form it expects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from eco_mpc.config import ConfigError

COMMANDS_FORM = "T:VX, T:VX:VY:YAW or T:stop (T in s, VX and VY in m/s, YAW in rad/s), comma-separated"
PUSH_FORM = "t=T,dir=DEG,impulse=NS (or force=N)[,duration=S], e.g. t=6,dir=90,impulse=1.0,duration=0.1"
PUSH_KEYS = ("t", "dir", "impulse", "force", "duration")
MAX_PUSH_FORCE_N = 1000.0
MAX_PUSH_DURATION_S = 2.0


class ScheduleError(ConfigError):
    """A schedule or push token that cannot be read; the message names it and the expected form."""


def _number(text: str, what: str, token: str, form: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ScheduleError(f"{token!r}: {what} {text!r} is not a number; expected {form}") from None
    if not math.isfinite(value):
        raise ScheduleError(f"{token!r}: {what} must be finite; expected {form}")
    return value


def _event(t: float, token: str, vx=0.0, vy=0.0, yaw_rate=0.0, stop=False):
    from eco_mpc.runner import CommandEvent
    from eco_mpc.walk_checks import check_command

    if t < 0.0:
        raise ScheduleError(f"{token!r}: time {t:g} s is negative; expected {COMMANDS_FORM}")
    try:
        check_command(vx, vy, yaw_rate)
    except ValueError as exc:
        raise ScheduleError(f"{token!r}: {exc}") from None
    return CommandEvent(t, vx, vy, yaw_rate, stop=stop)


def parse_event(token: str):
    """One ``T:VX``, ``T:VX:VY:YAW`` or ``T:stop`` token as a CommandEvent."""
    parts = [p.strip() for p in token.strip().split(":")]
    if len(parts) not in (2, 4) or not all(parts):
        raise ScheduleError(f"bad command event {token!r}: expected {COMMANDS_FORM}")
    t = _number(parts[0], "time", token, COMMANDS_FORM)
    if len(parts) == 2 and parts[1].lower() == "stop":
        return _event(t, token, stop=True)
    names = ("vx", "vy", "yaw rate")
    values = [_number(p, n, token, COMMANDS_FORM) for p, n in zip(parts[1:], names)]
    return _event(t, token, *values)


def _yaml_event(item, where: str):
    if isinstance(item, str):
        return parse_event(item)
    if not isinstance(item, dict):
        raise ScheduleError(f"{where}: {item!r} is neither a 'T:VX' string nor a mapping with t, vx, vy, "
                            "yaw_rate, stop")
    unknown = sorted(set(item) - {"t", "vx", "vy", "yaw_rate", "stop"})
    if unknown or "t" not in item:
        raise ScheduleError(f"{where}: {item!r} needs 't' and only vx, vy, yaw_rate, stop beside it"
                            + (f" (unknown: {unknown})" if unknown else ""))
    token = str(item)
    values = {k: _number(str(item.get(k, 0.0)), k, token, "numbers") for k in ("t", "vx", "vy", "yaw_rate")}
    stop = item.get("stop", False)
    if not isinstance(stop, bool):
        raise ScheduleError(f"{where}: {item!r}: stop must be true or false")
    return _event(values["t"], token, values["vx"], values["vy"], values["yaw_rate"], stop=stop)


def load_schedule_file(path: str | Path) -> list:
    """The events of a YAML schedule file (see the module docstring)."""
    import yaml

    p = Path(path)
    if not p.is_file():
        raise ScheduleError(f"command schedule file not found: {p}")
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        raise ScheduleError(f"command schedule {p} is not valid YAML: {exc}") from None
    if isinstance(data, dict):
        data = data.get("commands")
    if not isinstance(data, list) or not data:
        raise ScheduleError(f"command schedule {p}: expected a list of events (or a 'commands:' list)")
    return _ordered([_yaml_event(item, f"{p} event {i}") for i, item in enumerate(data)])


def _ordered(events: list) -> list:
    if events[0].t_s != 0.0:
        raise ScheduleError(f"the first command event is at t = {events[0].t_s:g} s; it must be at t = 0 "
                            "(e.g. '0:stop' to stand first)")
    for a, b in zip(events, events[1:]):
        if b.t_s <= a.t_s:
            raise ScheduleError(f"command events must be in increasing time: {b.t_s:g} s follows {a.t_s:g} s")
    return events


def parse_schedule(text: str) -> list:
    """A ``--commands`` value: a YAML file (an existing path, or a name ending in .yaml/.yml) or the
    short form ``"0:0.1,6:0.2,12:stop"``; returns the CommandEvents in time order."""
    text = text.strip()
    if text.endswith((".yaml", ".yml")) or Path(text).is_file():
        return load_schedule_file(text)
    tokens = [t for t in text.split(",") if t.strip()]
    if not tokens:
        raise ScheduleError(f"empty command schedule {text!r}: expected {COMMANDS_FORM}")
    return _ordered([parse_event(t) for t in tokens])


def check_schedule(events: list, duration_s: float) -> None:
    """Every event must fall inside the run."""
    late = [e.t_s for e in events if e.t_s >= duration_s]
    if late:
        raise ScheduleError(f"command event at t = {late[0]:g} s is not before the end of the run "
                            f"({duration_s:g} s)")


@dataclass(frozen=True)
class PushSpec:
    """A force pulse of ``force_n`` (N) for ``duration_s`` from ``t_s``, ``direction_deg`` in the
    heading frame at that time (0 forward, 90 left)."""

    t_s: float
    direction_deg: float
    force_n: float
    duration_s: float

    @property
    def impulse_ns(self) -> float:
        return self.force_n * self.duration_s


def parse_push(text: str) -> PushSpec:
    """One ``--push`` value (see :data:`PUSH_FORM`)."""
    values = {}
    for item in (i.strip() for i in text.split(",")):
        if not item:
            continue
        key, sep, raw = item.partition("=")
        key = key.strip().lower()
        if not sep or key not in PUSH_KEYS:
            raise ScheduleError(f"{text!r}: bad item {item!r}; expected {PUSH_FORM}")
        if key in values:
            raise ScheduleError(f"{text!r}: {key} is given twice")
        values[key] = _number(raw.strip(), key, item, PUSH_FORM)
    if "t" not in values:
        raise ScheduleError(f"{text!r}: no time t; expected {PUSH_FORM}")
    if ("impulse" in values) == ("force" in values):
        raise ScheduleError(f"{text!r}: give exactly one of impulse (N s) and force (N); expected {PUSH_FORM}")
    duration = values.get("duration", 0.1)
    if not (0.0 < duration <= MAX_PUSH_DURATION_S):
        raise ScheduleError(f"{text!r}: duration={duration:g} s is outside (0, {MAX_PUSH_DURATION_S:g}]")
    if values["t"] < 0.0:
        raise ScheduleError(f"{text!r}: t={values['t']:g} s is negative")
    force = values["force"] if "force" in values else values["impulse"] / duration
    if not (0.0 <= force <= MAX_PUSH_FORCE_N):
        raise ScheduleError(f"{text!r}: a force of {force:g} N is outside [0, {MAX_PUSH_FORCE_N:g}] "
                            f"(impulse = force x duration)")
    return PushSpec(values["t"], values.get("dir", 0.0), force, duration)


def check_pushes(pushes: list, duration_s: float) -> None:
    late = [p.t_s for p in pushes if p.t_s >= duration_s]
    if late:
        raise ScheduleError(f"--push at t = {late[0]:g} s is not before the end of the run ({duration_s:g} s)")


class TimedPushTrigger:
    """A push trigger for :func:`eco_mpc.runner.run_controller`: starts each push at its time, its
    direction turned into the world frame by the base heading then."""

    def __init__(self, pushes):
        self.pending = sorted(pushes, key=lambda p: p.t_s)
        self.fired: list = []

    def __call__(self, truth) -> list:
        from eco_mpc.simulator import Push
        from eco_mpc.verdict import yaw_of

        out = []
        while self.pending and truth.t >= self.pending[0].t_s - 1e-9:
            p = self.pending.pop(0)
            heading = math.degrees(yaw_of(truth.base_quat))
            out.append(Push.from_direction(truth.t, p.duration_s, p.force_n, p.direction_deg + heading))
            self.fired.append(p)
        return out


def argparse_type(parse):
    """``parse`` as an argparse ``type``: a :class:`ScheduleError` becomes the option's usage error."""
    import argparse

    def wrapped(text: str):
        try:
            return parse(text)
        except ScheduleError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    wrapped.__name__ = parse.__name__
    return wrapped
